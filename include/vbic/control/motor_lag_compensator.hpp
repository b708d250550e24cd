#pragma once
/// \file
/// Inverts the rotors' first-order lag (time constant τ from the robot description) so the
/// thrusts the allocation asks for are reached within one control period Δ instead of after a
/// few τ: the controller runs the motor model itself, λ̂⁺ = λ̂ + a (λ_cmd − λ̂) with
/// a = 1 − exp(−Δ/τ), and commands λ_cmd = λ̂ + (λ_des − λ̂)/a, clamped to the thrust limits.
/// Without it, the lag (18 ms on the paper's platform, against a 5 ms control period) eats the
/// phase margin of the stiff rotational mode that a tool-tip spring on a 0.55 m boom creates.

#include <Eigen/Core>

namespace vbic::control {

class MotorLagCompensator {
 public:
  /// τ ≥ 0 (0: no lag, commands pass through), Δ > 0, 0 ≤ λ_min < λ_max, all finite, and τ not
  /// so long against Δ that exp(−Δ/τ) rounds to 1. Throws std::invalid_argument otherwise. The
  /// model starts at `initial_thrusts_N` (finite).
  MotorLagCompensator(double time_constant_s, double control_period_s, double min_thrust_N, double max_thrust_N,
                      const Eigen::VectorXd& initial_thrusts_N);

  /// The command that brings the modelled thrusts to `desired_N` after one period (as close
  /// as the limits allow); advances the model by that period. Throws std::invalid_argument on a
  /// size mismatch or a non-finite value.
  [[nodiscard]] Eigen::VectorXd command(const Eigen::VectorXd& desired_N);
  [[nodiscard]] const Eigen::VectorXd& predicted_thrusts_N() const { return predicted_; }

 private:
  double blend_;
  double min_, max_;
  Eigen::VectorXd predicted_;
};

}  // namespace vbic::control
