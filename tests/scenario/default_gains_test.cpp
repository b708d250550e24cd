#include "vbic/scenario/default_gains.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace vbic::scenario {
namespace {

TEST(DefaultGains, DampingGivesTheChosenRatioIncludingTheToolsLever) {
  const robot::MultirotorDescription robot = robot::make_tilted_hexarotor();
  GainChoice c;
  const control::ImpedanceGains free = free_flight_gains(robot, c);
  const control::ImpedanceGains contact = interaction_gains(robot, c);
  // Translation: 2 ζ √(k m) per axis.
  EXPECT_NEAR(free.damping(3, 3), 2 * c.damping_ratio * std::sqrt(c.translational_N_per_m * robot.mass_kg), 1e-12);
  EXPECT_NEAR(contact.damping(4, 4), 2 * c.interaction_damping_ratio * std::sqrt(c.tangential_N_per_m * robot.mass_kg), 1e-12);
  // Yaw (z) about the centre of mass: the tip 0.55 m ahead adds K_t,y ℓ² to K_o.
  const double l = robot.tool.X_BE.translation().x();
  const double k_yaw = c.rotational_N_m_per_rad + c.tangential_N_per_m * l * l;
  EXPECT_NEAR(contact.damping(2, 2), 2 * c.damping_ratio * std::sqrt(k_yaw * robot.inertia_B(2, 2)), 1e-12);
  // Roll (x, along the boom) gets no lever.
  EXPECT_NEAR(contact.damping(0, 0), 2 * c.damping_ratio * std::sqrt(c.rotational_N_m_per_rad * robot.inertia_B(0, 0)), 1e-12);
  EXPECT_TRUE(contact.damp_relative_to_setpoint);
  EXPECT_FALSE(free.damp_relative_to_setpoint);
  EXPECT_DOUBLE_EQ(contact.stiffness.K_t(0, 0), c.normal_N_per_m);
}

}  // namespace
}  // namespace vbic::scenario
