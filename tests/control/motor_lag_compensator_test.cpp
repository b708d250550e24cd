#include "vbic/control/motor_lag_compensator.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace vbic::control {
namespace {

// A first-order motor stepped exactly over 1 ms sub-steps, as the simulated plant does.
Eigen::VectorXd motor_after(const Eigen::VectorXd& thrust, const Eigen::VectorXd& command, double tau, double period) {
  Eigen::VectorXd out = thrust;
  const int steps = static_cast<int>(std::lround(period / 1e-3));
  for (int k = 0; k < steps; ++k) out += (1.0 - std::exp(-1e-3 / tau)) * (command - out);
  return out;
}

TEST(MotorLagCompensator, ReachesTheDesiredThrustsWithinOnePeriod) {
  const double tau = 0.0182, period = 0.005;
  Eigen::VectorXd thrust = Eigen::VectorXd::Constant(6, 6.0);
  MotorLagCompensator comp(tau, period, 0.0, 12.5, thrust);
  const Eigen::VectorXd desired = (Eigen::VectorXd(6) << 6.5, 5.5, 7.0, 6.0, 5.8, 6.2).finished();
  const Eigen::VectorXd cmd = comp.command(desired);
  thrust = motor_after(thrust, cmd, tau, period);
  EXPECT_LT((thrust - desired).norm(), 1e-12);
  EXPECT_LT((comp.predicted_thrusts_N() - thrust).norm(), 1e-12);
  // Without compensation, the same step would have reached only 1 − e^{−Δ/τ} ≈ 24 % of the way.
  EXPECT_GT((cmd - Eigen::VectorXd::Constant(6, 6.0)).norm(), 4.0 * (desired - Eigen::VectorXd::Constant(6, 6.0)).norm());
}

TEST(MotorLagCompensator, ClampsToTheLimitsAndTracksTheClampedModel) {
  const double tau = 0.02, period = 0.005;
  Eigen::VectorXd thrust = Eigen::VectorXd::Constant(2, 6.0);
  MotorLagCompensator comp(tau, period, 0.0, 12.5, thrust);
  const Eigen::VectorXd cmd = comp.command(Eigen::Vector2d(12.0, 0.5));
  EXPECT_DOUBLE_EQ(cmd[0], 12.5);
  EXPECT_DOUBLE_EQ(cmd[1], 0.0);
  thrust = motor_after(thrust, cmd, tau, period);
  EXPECT_LT((comp.predicted_thrusts_N() - thrust).norm(), 1e-12);
}

TEST(MotorLagCompensator, PassesCommandsThroughWithoutLag) {
  MotorLagCompensator comp(0.0, 0.005, 0.0, 10.0, Eigen::VectorXd::Zero(3));
  EXPECT_EQ(comp.command(Eigen::Vector3d(1, 2, 3)), Eigen::Vector3d(1, 2, 3));
}

TEST(MotorLagCompensator, RejectsBadInput) {
  EXPECT_THROW(MotorLagCompensator(-1.0, 0.005, 0, 10, Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW(MotorLagCompensator(0.01, 0.0, 0, 10, Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW(MotorLagCompensator(0.01, 0.005, 5, 1, Eigen::VectorXd::Zero(3)), std::invalid_argument);
  MotorLagCompensator comp(0.01, 0.005, 0, 10, Eigen::VectorXd::Zero(3));
  EXPECT_THROW((void)comp.command(Eigen::VectorXd::Zero(2)), std::invalid_argument);
}

}  // namespace
}  // namespace vbic::control
