// The contact law as the simulated world realises it: stiffness, read-back force, friction.
#include "vbic/sim/contact_model.hpp"

#include "support/test_meshes.hpp"
#include "vbic/sim/world.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>

namespace vbic::sim {
namespace {

using geometry::Posed;
using geometry::Wrenchd;

TEST(ContactModel, ErpCfmFollowTheOdeManual) {
  ContactParameters c;
  c.stiffness_N_per_m = 2000;
  c.damping_N_s_per_m = 30;
  const SoftConstraint s = soft_constraint(c, 1e-3);
  EXPECT_NEAR(s.erp, 2.0 / 32.0, 1e-15);
  EXPECT_NEAR(s.cfm, 1.0 / 32.0, 1e-15);
  EXPECT_THROW((void)soft_constraint(c, 0.0), std::invalid_argument);
  c.friction_coefficient = -0.1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

// The vehicle without gravity, a wall at x = 1 m facing −x, the tool (along +x_B) against it,
// pushed by a constant force at the centre of mass. Heavy rotational inertia keeps the body
// from turning about the tip, so the tests see the contact law alone.
class PressedTool : public ::testing::Test {
 protected:
  void SetUp() override {
    robot_ = robot::make_tilted_hexarotor();
    robot_.inertia_B = Eigen::Matrix3d::Identity() * 1e4;
    params_.gravity_mps2 = 0;
    params_.contact.stiffness_N_per_m = 5000;
    params_.contact.damping_N_s_per_m = 60;
    params_.contact.friction_coefficient = 0.3;
  }
  World make_world() {
    World world(robot_, params_);
    Posed X_WT = Posed::Identity();
    X_WT.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X_WT.translation() = Eigen::Vector3d(1.0, 0.0, 1.0);
    world.add_target(testing::wall_facing_plus_x(2.0, 40), X_WT);
    BodyState start;
    start.X_WB.translation() = Eigen::Vector3d(1.0 - robot_.tool.X_BE.translation().x(), 0.013, 1.0);
    world.reset_robot(start, Eigen::VectorXd::Zero(6));
    return world;
  }
  robot::MultirotorDescription robot_;
  WorldParams params_;
};

TEST_F(PressedTool, ReadsBackTheForceAndPenetratesByFOverK) {
  for (double force : {2.0, 5.0, 8.0}) {
    World world = make_world();
    Wrenchd push = Wrenchd::Zero();
    push[3] = force;
    world.set_disturbance_W(push);
    for (int k = 0; k < 3000; ++k) world.step();
    const ContactReading& c = world.contact();
    ASSERT_TRUE(c.in_contact);
    // The sensor sees the wall pushing the tool back along −x_E, within 2 % at rest.
    EXPECT_NEAR(-c.W_E[3], force, 0.02 * force);
    EXPECT_LT(c.W_E.segment<2>(4).norm(), 1e-3 * force);
    EXPECT_LT(c.W_E.head<3>().norm(), 1e-3 * force);  // through the tip: no moment about E
    EXPECT_NEAR(c.penetration_m, force / params_.contact.stiffness_N_per_m, 0.02 * force / params_.contact.stiffness_N_per_m);
    EXPECT_NEAR(c.n_W.x(), -1.0, 1e-9);
    EXPECT_LT(world.body_state().V_B.norm(), 1e-5);
  }
}

// Pressed with N = 5 N, a tangential push of 0.9 μN holds in every direction and 1.2 μN slides
// with acceleration (F_t − μN)/m in the direction of the push.
TEST_F(PressedTool, FrictionHoldsBelowMuNAndSlidesAboveInEveryDirection) {
  const double normal_N = 5.0;
  const double mu = params_.contact.friction_coefficient;
  for (double angle_deg : {0.0, 30.0, 45.0, 90.0, 135.0, 200.0}) {
    const double a = angle_deg * std::numbers::pi / 180.0;
    const Eigen::Vector3d tangent(0.0, std::cos(a), std::sin(a));
    for (double ratio : {0.9, 1.2}) {
      World world = make_world();
      Wrenchd push = Wrenchd::Zero();
      push[3] = normal_N;
      world.set_disturbance_W(push);
      for (int k = 0; k < 1000; ++k) world.step();  // settle the normal force first
      push.tail<3>() += ratio * mu * normal_N * tangent;
      world.set_disturbance_W(push);
      for (int k = 0; k < 100; ++k) world.step();
      const Eigen::Vector3d p0 = world.body_state().X_WB.translation();
      const double t0 = world.time_s();
      const Eigen::Vector3d v0 = world.body_state().X_WB.linear() * world.body_state().V_B.tail<3>();
      for (int k = 0; k < 400; ++k) world.step();
      const double dt = world.time_s() - t0;
      const Eigen::Vector3d moved = world.body_state().X_WB.translation() - p0;
      const Eigen::Vector3d tangential = moved - moved.x() * Eigen::Vector3d::UnitX();
      ASSERT_TRUE(world.contact().in_contact);
      if (ratio < 1.0) {
        EXPECT_LT(tangential.norm(), 1e-5) << angle_deg << "°: stuck below μN";
      } else {
        const double expected_a = (ratio - 1.0) * mu * normal_N / robot_.mass_kg;
        const double expected = v0.dot(tangent) * dt + 0.5 * expected_a * dt * dt;
        EXPECT_NEAR(tangential.dot(tangent), expected, 0.05 * expected) << angle_deg << "°";
        EXPECT_LT((tangential - tangential.dot(tangent) * tangent).norm(), 0.01 * expected) << angle_deg << "°";
      }
    }
  }
}

}  // namespace
}  // namespace vbic::sim
