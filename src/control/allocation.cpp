#include "vbic/control/allocation.hpp"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace vbic::control {

WrenchAllocator::WrenchAllocator(const robot::MultirotorDescription& robot)
    : M_(robot::wrench_map(robot)),
      min_thrust_(robot.min_thrust_N),
      max_thrust_(robot.max_thrust_N),
      thrust_coefficient_(robot.thrust_coefficient) {
  if (M_.cols() != 6) {
    throw std::invalid_argument("WrenchAllocator: expected 6 rotors (a square wrench map), got " +
                                std::to_string(M_.cols()));
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M_);
  const auto& s = svd.singularValues();
  condition_ = s[s.size() - 1] > 0 ? s[0] / s[s.size() - 1] : std::numeric_limits<double>::infinity();
  // Real tilted layouts sit at 4-10 (in N·m and N rows); past 1e3 every lateral request
  // saturates, so such a layout is treated as not fully actuated.
  if (!(condition_ < 1e3)) {
    throw std::invalid_argument("WrenchAllocator: the rotor layout is not fully actuated (condition number of M " +
                                std::to_string(condition_) + "); tilt the rotors");
  }
  M_inv_ = Eigen::Matrix<double, 6, 6>(M_).inverse();
}

AllocationResult WrenchAllocator::allocate(const geometry::Wrenchd& W_B, const geometry::Wrenchd& W_gravity_B) const {
  if (!W_B.allFinite() || !W_gravity_B.allFinite()) {
    throw std::invalid_argument("WrenchAllocator::allocate: the wrenches must be finite");
  }
  AllocationResult r;
  Eigen::VectorXd lambda_g = M_inv_ * W_gravity_B;
  const Eigen::VectorXd lambda_rest = M_inv_ * (W_B - W_gravity_B);
  // A finite request so large that M⁻¹ W overflows would give 0 · inf = NaN thrusts below.
  if (!lambda_g.allFinite() || !lambda_rest.allFinite()) {
    throw std::invalid_argument("WrenchAllocator::allocate: the wrenches are too large (the thrusts they ask for "
                                "overflow); expected wrenches of physical size");
  }
  if ((lambda_g.array() < min_thrust_ - 1e-12).any() || (lambda_g.array() > max_thrust_ + 1e-12).any()) {
    r.gravity_feasible = false;
    r.thrusts_N = lambda_g.cwiseMax(min_thrust_).cwiseMin(max_thrust_);
    r.scale = 0.0;
    r.saturated = true;
  } else {
    // λ(s) = λ_g + s λ_rest is affine in s: the largest s in [0, 1] keeping every rotor within
    // its limits is the smallest ratio over the rotors that move towards a limit.
    double s = 1.0;
    for (Eigen::Index i = 0; i < lambda_rest.size(); ++i) {
      if (lambda_rest[i] > 0) s = std::min(s, (max_thrust_ - lambda_g[i]) / lambda_rest[i]);
      if (lambda_rest[i] < 0) s = std::min(s, (min_thrust_ - lambda_g[i]) / lambda_rest[i]);
    }
    s = std::clamp(s, 0.0, 1.0);
    r.scale = s;
    r.saturated = s < 1.0;
    r.thrusts_N = (lambda_g + s * lambda_rest).cwiseMax(min_thrust_).cwiseMin(max_thrust_);
  }
  r.achieved = M_ * r.thrusts_N;
  r.shortfall = W_B - r.achieved;
  return r;
}

Eigen::VectorXd WrenchAllocator::rotor_speeds(const Eigen::VectorXd& thrusts_N) const {
  if (thrusts_N.size() != M_.cols() || !thrusts_N.allFinite() || (thrusts_N.array() < 0).any()) {
    throw std::invalid_argument("WrenchAllocator::rotor_speeds: expected " + std::to_string(M_.cols()) +
                                " finite, non-negative thrusts");
  }
  return (thrusts_N / thrust_coefficient_).cwiseSqrt();
}

}  // namespace vbic::control
