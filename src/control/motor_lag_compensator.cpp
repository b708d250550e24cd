#include "vbic/control/motor_lag_compensator.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace vbic::control {

MotorLagCompensator::MotorLagCompensator(double time_constant_s, double control_period_s, double min_thrust_N,
                                         double max_thrust_N, const Eigen::VectorXd& initial_thrusts_N)
    : min_(min_thrust_N), max_(max_thrust_N), predicted_(initial_thrusts_N) {
  if (!(std::isfinite(time_constant_s) && time_constant_s >= 0)) {
    throw std::invalid_argument("MotorLagCompensator: time_constant_s must be >= 0, got " + std::to_string(time_constant_s));
  }
  if (!(std::isfinite(control_period_s) && control_period_s > 0)) {
    throw std::invalid_argument("MotorLagCompensator: control_period_s must be > 0, got " + std::to_string(control_period_s));
  }
  if (!(std::isfinite(min_thrust_N) && std::isfinite(max_thrust_N) && 0 <= min_thrust_N && min_thrust_N < max_thrust_N)) {
    throw std::invalid_argument("MotorLagCompensator: expected 0 <= min < max thrust");
  }
  if (!initial_thrusts_N.allFinite()) throw std::invalid_argument("MotorLagCompensator: initial thrusts must be finite");
  blend_ = time_constant_s > 0 ? 1.0 - std::exp(-control_period_s / time_constant_s) : 1.0;
  if (!(blend_ > 0)) {  // exp(−Δ/τ) rounds to 1: the model would never move, and command() divides by 0
    throw std::invalid_argument("MotorLagCompensator: time_constant_s " + std::to_string(time_constant_s) +
                                " is so long against control_period_s " + std::to_string(control_period_s) +
                                " that the motors would never move");
  }
  predicted_ = predicted_.cwiseMax(min_).cwiseMin(max_);
}

Eigen::VectorXd MotorLagCompensator::command(const Eigen::VectorXd& desired_N) {
  if (desired_N.size() != predicted_.size() || !desired_N.allFinite()) {
    throw std::invalid_argument("MotorLagCompensator::command: expected " + std::to_string(predicted_.size()) +
                                " finite thrusts, got " + std::to_string(desired_N.size()));
  }
  const Eigen::VectorXd cmd = (predicted_ + (desired_N - predicted_) / blend_).cwiseMax(min_).cwiseMin(max_);
  predicted_ += blend_ * (cmd - predicted_);
  return cmd;
}

}  // namespace vbic::control
