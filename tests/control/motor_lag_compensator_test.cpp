#include "vbic/control/motor_lag_compensator.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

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

TEST(MotorLagCompensator, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const Eigen::VectorXd six = Eigen::VectorXd::Constant(6, 3.0);
  const auto make = [&](double tau, double period, double lo, double hi, const Eigen::VectorXd& initial) {
    return [=] { MotorLagCompensator m(tau, period, lo, hi, initial); };
  };
  MotorLagCompensator m(0.02, 0.005, 0.0, 10.0, six);
  vbic::testing::expect_all_rejected({
      {"tau NaN", make(kNaN, 0.005, 0, 10, six), "time_constant_s"},
      {"tau inf", make(kInf, 0.005, 0, 10, six), "time_constant_s"},
      {"tau -1", make(-1, 0.005, 0, 10, six), "time_constant_s"},
      {"tau so long the model never moves", make(1e300, 0.005, 0, 10, six), "time_constant_s"},
      {"period 0", make(0.02, 0.0, 0, 10, six), "control_period_s"},
      {"period NaN", make(0.02, kNaN, 0, 10, six), "control_period_s"},
      {"min NaN", make(0.02, 0.005, kNaN, 10, six), "thrust"},
      {"max inf", make(0.02, 0.005, 0, kInf, six), "thrust"},
      {"min above max", make(0.02, 0.005, 5, 1, six), "thrust"},
      {"initial NaN", make(0.02, 0.005, 0, 10, Eigen::VectorXd::Constant(6, kNaN)), "initial"},
      {"command of the wrong size", [&] { (void)m.command(Eigen::VectorXd::Zero(4)); }, "expected 6"},
      {"empty command", [&] { (void)m.command(Eigen::VectorXd()); }, "expected 6"},
      {"NaN command", [&] { (void)m.command(Eigen::VectorXd::Constant(6, kNaN)); }, "finite"},
  });
}

}  // namespace
}  // namespace vbic::control
