// The controller a robot runs, tick by tick: the same numbers as its parts called by hand, the
// hover wrench delivered by the rotors, gain switches paid by the tank to the joule, and bad
// input refused before anything moves.
#include "vbic/control/interaction_controller.hpp"

#include "vbic/control/spatial_spring.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace vbic::control {
namespace {

using geometry::Posed;
using geometry::Twistd;

const robot::MultirotorDescription& hexarotor() {
  static const robot::MultirotorDescription robot = robot::make_tilted_hexarotor();
  return robot;
}

ImpedanceGains gains_for(const robot::MultirotorDescription& robot, double k_translation) {
  ImpedanceGains g;
  g.stiffness = SpringStiffness::diagonal(Eigen::Vector3d::Constant(k_translation), Eigen::Vector3d::Constant(8));
  g.damping.diagonal() << 1.5, 1.5, 1.5, 12, 12, 12;
  g.mass_kg = robot.mass_kg;
  g.X_BE = robot.tool.X_BE;
  return g;
}

InteractionControllerParams params_for(double k_translation = 60) {
  InteractionControllerParams p;
  p.gains = gains_for(hexarotor(), k_translation);
  return p;
}

Eigen::VectorXd hover_thrusts(const robot::MultirotorDescription& robot) {
  geometry::Wrenchd W_g = geometry::Wrenchd::Zero();
  W_g[5] = robot.mass_kg * 9.81;
  return Eigen::MatrixXd(robot::wrench_map(robot)).fullPivLu().solve(W_g);
}

// A state off the setpoint, tilted and moving, so that every term of the law is non-zero.
robot::BodyState disturbed_state(double s) {
  robot::BodyState x;
  x.X_WB = geometry::make_pose(Eigen::AngleAxisd(0.1 + 0.02 * s, Eigen::Vector3d(0.3, -0.5, 1).normalized()).toRotationMatrix(),
                               Eigen::Vector3d(1.0 + 0.01 * s, -0.2, 1.5));
  x.V_B << 0.05, -0.02, 0.1, 0.2 - 0.01 * s, 0.1, -0.05;
  return x;
}

TEST(InteractionController, OneTickIsTheLawTheTankTheAllocationAndTheMotorLagInTurn) {
  const robot::MultirotorDescription& robot = hexarotor();
  const InteractionControllerParams p = params_for();
  const Eigen::VectorXd start = hover_thrusts(robot);
  InteractionController controller(robot, p, start);
  EnergyTank tank(p.tank);
  const WrenchAllocator allocator(robot);
  MotorLagCompensator motors(robot.motor_time_constant_s, 1.0 / p.control_rate_hz, robot.min_thrust_N,
                             robot.max_thrust_N, start);
  const Twistd V_D = (Twistd() << 0.0, 0.0, 0.3, 0.2, 0.0, 0.0).finished();
  for (int k = 0; k < 20; ++k) {
    const robot::BodyState x = disturbed_state(k);
    const Posed X_WD = geometry::make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1.6, -0.2, 1.5 + 0.01 * k));
    const ControlTick tick = controller.tick(x, X_WD, V_D);
    const TankLimitedCommand law = tank_limited_impedance(x.X_WB, x.V_B, X_WD, V_D, p.gains, tank, 1.0 / p.control_rate_hz);
    const AllocationResult allocation = allocator.allocate(law.command.W_B, law.command.W_gravity_B);
    const Eigen::VectorXd commands = motors.command(allocation.thrusts_N);
    EXPECT_EQ(tick.law.command.W_B, law.command.W_B) << "tick " << k;
    EXPECT_EQ(tick.law.speed_fraction, law.speed_fraction) << "tick " << k;
    EXPECT_EQ(tick.allocation.thrusts_N, allocation.thrusts_N) << "tick " << k;
    EXPECT_EQ(tick.rotor_commands_N, commands) << "tick " << k;
    EXPECT_EQ(controller.tank().energy_J(), tank.energy_J()) << "tick " << k;
  }
}

TEST(InteractionController, AtRestOnTheSetpointTheRotorsCarryTheWeightAndNothingElse) {
  const robot::MultirotorDescription& robot = hexarotor();
  InteractionController controller(robot, params_for(), hover_thrusts(robot));
  robot::BodyState x;
  x.X_WB = geometry::make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.5, 0.5, 1.0));
  for (int k = 0; k < 5; ++k) {
    const ControlTick tick = controller.tick(x, x.X_WB * robot.tool.X_BE, Twistd::Zero());
    EXPECT_DOUBLE_EQ(tick.allocation.scale, 1.0);
    const geometry::Wrenchd delivered = robot::wrench_map(robot) * tick.allocation.thrusts_N;
    EXPECT_NEAR(delivered[5], robot.mass_kg * 9.81, 1e-9);  // ΣT along z_B: the weight
    EXPECT_NEAR(delivered.head<5>().norm(), 0.0, 1e-9);
    // The model of the motors already sits at hover: the commands are the thrusts themselves.
    EXPECT_LT((tick.rotor_commands_N - tick.allocation.thrusts_N).norm(), 1e-9);
  }
}

TEST(InteractionController, StifferGainsAreBoughtFromTheTankAtTheCurrentElongation) {
  const robot::MultirotorDescription& robot = hexarotor();
  InteractionControllerParams p = params_for(60);
  p.tank.initial_J = 10.0;
  p.tank.min_J = 1.0;
  InteractionController controller(robot, p, hover_thrusts(robot));
  robot::BodyState x;
  const Posed X_WD = geometry::make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.1, 0.0, 0.0)) * robot.tool.X_BE;
  const Posed X_DE = geometry::inverse(X_WD) * x.X_WB * robot.tool.X_BE;  // 10 cm along −x_D
  const ImpedanceGains stiff = gains_for(robot, 600);
  const double added_J = spring_energy(X_DE, stiff.stiffness) - spring_energy(X_DE, p.gains.stiffness);
  ASSERT_NEAR(added_J, 0.5 * (600 - 60) * 0.01, 1e-12);  // ½ Δk δ²
  const auto change = controller.switch_gains(stiff, x, X_WD);
  EXPECT_TRUE(change.accepted);
  EXPECT_NEAR(controller.tank().energy_J(), 10.0 - added_J, 1e-12);
  EXPECT_EQ(controller.gains().stiffness.K_t, stiff.stiffness.K_t);
  // Back to soft: the spring returns the energy to the tank.
  EXPECT_TRUE(controller.switch_gains(p.gains, x, X_WD).accepted);
  EXPECT_NEAR(controller.tank().energy_J(), 10.0, 1e-12);
  // Ten times stiffer than that costs more than the tank holds above its minimum: refused.
  const auto refused = controller.switch_gains(gains_for(robot, 6000), x, X_WD);
  EXPECT_FALSE(refused.accepted);
  EXPECT_NEAR(controller.tank().energy_J(), 10.0, 1e-12);
  EXPECT_EQ(controller.gains().stiffness.K_t, p.gains.stiffness.K_t);
}

TEST(InteractionController, RejectsBadParamsStatesAndGains) {
  const robot::MultirotorDescription& robot = hexarotor();
  const Eigen::VectorXd hover = hover_thrusts(robot);
  InteractionControllerParams p = params_for();
  p.control_rate_hz = 5;
  EXPECT_THROW(InteractionController(robot, p, hover), std::invalid_argument);
  p = params_for();
  p.control_rate_hz = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(InteractionController(robot, p, hover), std::invalid_argument);
  p = params_for();
  p.gains.mass_kg *= 1.1;
  EXPECT_THROW(InteractionController(robot, p, hover), std::invalid_argument);
  p = params_for();
  p.gains.X_BE.translation().x() += 0.1;
  EXPECT_THROW(InteractionController(robot, p, hover), std::invalid_argument);
  p = params_for();
  EXPECT_THROW(InteractionController(robot, p, Eigen::VectorXd::Zero(4)), std::invalid_argument);

  InteractionController controller(robot, params_for(), hover);
  robot::BodyState nan_state;
  nan_state.X_WB.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)controller.tick(nan_state, Posed::Identity(), Twistd::Zero()), std::invalid_argument);
  robot::BodyState x;
  Twistd nan_twist = Twistd::Zero();
  nan_twist[0] = std::numeric_limits<double>::infinity();
  EXPECT_THROW((void)controller.tick(x, Posed::Identity(), nan_twist), std::invalid_argument);
  EXPECT_THROW((void)controller.switch_gains(gains_for(robot, 60), nan_state, Posed::Identity()), std::invalid_argument);
  ImpedanceGains heavier = gains_for(robot, 60);
  heavier.mass_kg += 1.0;
  EXPECT_THROW((void)controller.switch_gains(heavier, x, Posed::Identity()), std::invalid_argument);
}

}  // namespace
}  // namespace vbic::control
