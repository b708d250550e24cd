#pragma once
/// \file
/// Control allocation for a fully-actuated multirotor (seed paper Sec. II-D): rotor thrusts
/// λ = M⁻¹ W_c for a commanded body wrench, within the thrust limits. When the wrench does not
/// fit, gravity compensation is kept and the rest is scaled down uniformly (ratio test: the
/// thrusts are affine in the scale, so the largest feasible scale is a minimum over rotors),
/// which keeps the direction of the commanded correction; the shortfall is reported.

#include "vbic/geometry/se3.hpp"
#include "vbic/robot/multirotor.hpp"

#include <Eigen/Core>

namespace vbic::control {

struct AllocationResult {
  Eigen::VectorXd thrusts_N;                                  ///< λ, within [min, max]
  geometry::Wrenchd achieved = geometry::Wrenchd::Zero();     ///< M λ, in B (m; f)
  geometry::Wrenchd shortfall = geometry::Wrenchd::Zero();    ///< requested − achieved
  double scale = 1.0;           ///< share of the wrench beyond gravity compensation delivered, [0, 1]
  bool saturated = false;       ///< some rotor is at a limit because of this request
  bool gravity_feasible = true; ///< false: even gravity compensation alone does not fit (clamped)
};

class WrenchAllocator {
 public:
  /// Throws std::invalid_argument if the description is invalid or the layout is not fully
  /// actuated (M must be square and invertible: rank and condition number are checked).
  explicit WrenchAllocator(const robot::MultirotorDescription& robot);

  /// Thrusts for the commanded wrench `W_B` (in B, about its origin) with `W_gravity_B` the part
  /// that must be kept (gravity compensation). Throws std::invalid_argument on non-finite input
  /// or a wrench so large that the thrusts it asks for overflow.
  [[nodiscard]] AllocationResult allocate(const geometry::Wrenchd& W_B, const geometry::Wrenchd& W_gravity_B) const;

  /// Rotor speeds (rad/s) that produce the thrusts: ω = √(λ / k_f). Throws
  /// std::invalid_argument unless there is one finite, non-negative thrust per rotor.
  [[nodiscard]] Eigen::VectorXd rotor_speeds(const Eigen::VectorXd& thrusts_N) const;

  [[nodiscard]] const Eigen::Matrix<double, 6, Eigen::Dynamic>& wrench_map() const { return M_; }
  [[nodiscard]] double condition_number() const { return condition_; }

 private:
  Eigen::Matrix<double, 6, Eigen::Dynamic> M_;
  Eigen::Matrix<double, Eigen::Dynamic, 6> M_inv_;
  double min_thrust_, max_thrust_, thrust_coefficient_;
  double condition_ = 0;
};

}  // namespace vbic::control
