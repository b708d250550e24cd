#pragma once
/// \file
/// The spatial spring of the impedance controller (seed paper Sec. II-D, its ref. [20];
/// Stramigioli / Fasse–Broenink): a geometric spring between the end-effector frame E and the
/// desired frame D, its potential energy and its wrench. Formulas: shared/docs/equations.md.
///
/// The spring acts on X_DE = (R, ξ), the pose of E in D. Stiffness matrices K_o (rotation,
/// N·m/rad), K_t (translation, N/m) and K_c (coupling) are symmetric; they act along D's axes
/// near the identity (away from it V averages K_t in D's and in E's axes);
/// the co-stiffness G_x = ½ tr(K_x) I − K_x. Near the identity the spring is linear and
/// decoupled: V ≈ ½ ξᵀ K_t ξ + ½ θᵀ K_o θ, f ≈ −K_t ξ.

#include "vbic/geometry/se3.hpp"
#include "vbic/geometry/so3.hpp"

#include <Eigen/Core>

namespace vbic::control {

/// Stiffness of the spring, in D's axes. Plain data; `validate` checks it at the boundary.
struct SpringStiffness {
  Eigen::Matrix3d K_o = Eigen::Matrix3d::Zero();  ///< rotational, N·m/rad
  Eigen::Matrix3d K_t = Eigen::Matrix3d::Zero();  ///< translational, N/m
  Eigen::Matrix3d K_c = Eigen::Matrix3d::Zero();  ///< coupling (usually zero)

  /// Diagonal stiffness along D's axes: translation (N/m) and rotation (N·m/rad) per axis.
  static SpringStiffness diagonal(const Eigen::Vector3d& k_t, const Eigen::Vector3d& k_o);
  /// Throws std::invalid_argument unless every matrix is finite and symmetric, and K_t, K_o
  /// are positive semi-definite.
  void validate() const;
};

namespace detail {
template <typename S>
S sqrt_nonneg(const S& x) {
  using std::sqrt;
  return sqrt(x);
}
}  // namespace detail
using detail::sqrt_nonneg;

/// Co-stiffness G = ½ tr(K) I − K.
template <typename S>
Eigen::Matrix<S, 3, 3> co_stiffness(const Eigen::Matrix<S, 3, 3>& K) {
  return S(0.5) * K.trace() * Eigen::Matrix<S, 3, 3>::Identity() - K;
}

/// Potential energy stored in the spring at X_DE = (R, ξ) (J); zero at the identity.
template <typename S>
S spring_energy(const geometry::Pose<S>& X_DE, const SpringStiffness& k) {
  using M3 = Eigen::Matrix<S, 3, 3>;
  const M3 R = X_DE.linear();
  const M3 xi = geometry::hat(Eigen::Matrix<S, 3, 1>(X_DE.translation()));
  const M3 Gt = co_stiffness<S>(k.K_t.cast<S>());
  const M3 Gc = co_stiffness<S>(k.K_c.cast<S>());
  // −tr(G_o R) + tr(G_o) equals ((1 − cos θ)/θ²) θᵀ K_o θ for θ = log R (K_o symmetric);
  // this form keeps its precision for small rotations, where the traces cancel.
  using std::cos;
  const Eigen::Matrix<S, 3, 1> theta = geometry::log_so3(R);
  const S t2 = theta.squaredNorm();
  const S c = t2 < S(1e-8) ? S(0.5) - t2 / S(24) : (S(1) - cos(sqrt_nonneg(t2))) / t2;
  return S(-0.25) * (xi * Gt * xi).trace() - S(0.25) * (xi * R * Gt * R.transpose() * xi).trace() +
         c * theta.dot(k.K_o.cast<S>() * theta) + (Gc * R.transpose() * xi).trace();
}

/// Wrench W_E = (m; f) the spring exerts on E, in E's coordinates (angular part first).
/// Its power against the twist T_E of E relative to D (in E) is −dV/dt.
template <typename S>
geometry::Wrench<S> spring_wrench(const geometry::Pose<S>& X_DE, const SpringStiffness& k) {
  using M3 = Eigen::Matrix<S, 3, 3>;
  const M3 R = X_DE.linear();
  const M3 xi = geometry::hat(Eigen::Matrix<S, 3, 1>(X_DE.translation()));
  const M3 Go = co_stiffness<S>(k.K_o.cast<S>());
  const M3 Gt = co_stiffness<S>(k.K_t.cast<S>());
  const M3 Gc = co_stiffness<S>(k.K_c.cast<S>());
  const M3 m_hat = -(S(2) * geometry::as(M3(Go * R)) + geometry::as(M3(Gt * R.transpose() * xi * xi * R)) +
                     S(2) * geometry::as(M3(Gc * xi * R)));
  const M3 f_hat = -(R.transpose() * geometry::as(M3(Gt * xi)) * R + geometry::as(M3(Gt * R.transpose() * xi * R)) +
                     S(2) * geometry::as(M3(Gc * R)));
  geometry::Wrench<S> W;
  W << geometry::vee(m_hat), geometry::vee(f_hat);
  return W;
}

}  // namespace vbic::control
