#pragma once
/// \file
/// The rotation group SO(3): hat and vee, exponential and logarithm, and the Jacobians of exp.
///
/// Conventions. R_AB is the orientation of frame B in frame A: it maps coordinates in B to
/// coordinates in A (p_A = R_AB p_B). A rotation vector ω (radians) is the unit axis times the
/// angle θ = |ω|; exp_so3(ω) = I + (sin θ/θ) ω̂ + ((1 − cos θ)/θ²) ω̂² (Rodrigues).
/// The right Jacobian J_r(ω) is defined by exp(ω + δ) = exp(ω) exp(J_r(ω) δ) + O(|δ|²), the
/// left one by exp(ω + δ) = exp(J_l(ω) δ) exp(ω) + O(|δ|²); J_l(ω) = J_r(−ω) = J_r(ω)ᵀ. The
/// left Jacobian is also the matrix V of SE(3)'s exponential (se3.hpp).
///
/// Scalars. Every function is templated on the scalar of its Eigen argument, so Ceres Jets and
/// Eigen::AutoDiffScalar work: maths calls are unqualified after `using std::sin;` (ADL), scalars
/// are built as `S(0.5)`, and below |ω| = 1e-3 Taylor series replace the closed forms, so no
/// square root of zero is ever differentiated. The result at exactly θ = 0 is exact.
///
/// Cost. These functions are cheap and validate nothing: they run inside solvers and control
/// loops. Callers taking rotations across an API boundary check them with is_rotation().

#include <Eigen/Core>
#include <Eigen/LU>

#include <cmath>
#include <type_traits>

namespace vbic::geometry {

namespace detail {

/// Below this θ² the series branches are used (θ < 1e-3). Truncated after the θ⁴ term, each
/// series is off by less than θ⁶/5040 < 2e-22 relative; above it the closed forms lose at most
/// about 12 eps/θ² ≈ 3e-9 relative, on coefficients multiplying ω̂², whose size is θ² ≤ 1e-6.
inline constexpr double kSmallAngleSq = 1e-6;

/// Coefficients of Rodrigues' formula and of the SO(3) Jacobians at θ² = |ω|².
template <typename S>
struct So3Coefficients {
  S a;  ///< sin θ / θ
  S b;  ///< (1 − cos θ) / θ²
  S c;  ///< (θ − sin θ) / θ³
};

template <typename S>
So3Coefficients<S> so3_coefficients(const S& theta_sq) {
  using std::sin;
  using std::sqrt;
  if (theta_sq < S(kSmallAngleSq)) {
    const S t4 = theta_sq * theta_sq;
    return {S(1) - theta_sq / S(6) + t4 / S(120), S(0.5) - theta_sq / S(24) + t4 / S(720),
            S(1) / S(6) - theta_sq / S(120) + t4 / S(5040)};
  }
  const S theta = sqrt(theta_sq);
  const S sin_theta = sin(theta);
  const S sin_half = sin(theta / S(2));
  // 1 − cos θ = 2 sin²(θ/2) has no cancellation.
  return {sin_theta / theta, S(2) * sin_half * sin_half / theta_sq,
          (theta - sin_theta) / (theta_sq * theta)};
}

/// d(θ) = 1/θ² − (1 + cos θ)/(2 θ sin θ) = 1/θ² − cot(θ/2)/(2θ), the ω̂² coefficient of the
/// inverse Jacobians. Written with cot(θ/2), it stays finite through θ = π (singular at 2π).
template <typename S>
S so3_inverse_coefficient(const S& theta_sq) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  if (theta_sq < S(kSmallAngleSq)) {
    return S(1) / S(12) + theta_sq / S(720) + theta_sq * theta_sq / S(30240);
  }
  const S theta = sqrt(theta_sq);
  const S half = theta / S(2);
  return S(1) / theta_sq - cos(half) / (S(2) * theta * sin(half));
}

}  // namespace detail

/// The skew-symmetric matrix ω̂ with ω̂ x = ω × x for every 3-vector x.
template <typename Derived>
Eigen::Matrix3<typename Derived::Scalar> hat(const Eigen::MatrixBase<Derived>& omega) {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, 3);
  using S = typename Derived::Scalar;
  Eigen::Matrix3<S> m;
  m(0, 0) = S(0);
  m(0, 1) = -omega(2);
  m(0, 2) = omega(1);
  m(1, 0) = omega(2);
  m(1, 1) = S(0);
  m(1, 2) = -omega(0);
  m(2, 0) = -omega(1);
  m(2, 1) = omega(0);
  m(2, 2) = S(0);
  return m;
}

/// The inverse of hat(). For a matrix that is not skew-symmetric it returns vee(as(m)), the
/// vector of its skew-symmetric part (exactly ω for m = hat(ω)).
template <typename Derived>
Eigen::Vector3<typename Derived::Scalar> vee(const Eigen::MatrixBase<Derived>& m) {
  EIGEN_STATIC_ASSERT_MATRIX_SPECIFIC_SIZE(Derived, 3, 3);
  using S = typename Derived::Scalar;
  return Eigen::Vector3<S>((m(2, 1) - m(1, 2)) / S(2), (m(0, 2) - m(2, 0)) / S(2),
                           (m(1, 0) - m(0, 1)) / S(2));
}

/// The skew-symmetric part as(A) = ½ (A − Aᵀ) of a square matrix.
template <typename Derived>
typename Derived::PlainObject as(const Eigen::MatrixBase<Derived>& a) {
  using S = typename Derived::Scalar;
  return (a - a.transpose()) / S(2);
}

/// The rotation exp(ω̂) for a rotation vector ω (radians; any length whose square is finite:
/// beyond |ω| ≈ 1e154 the result is NaN, and a non-finite ω gives NaN).
template <typename Derived>
Eigen::Matrix3<typename Derived::Scalar> exp_so3(const Eigen::MatrixBase<Derived>& omega) {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, 3);
  using S = typename Derived::Scalar;
  const Eigen::Vector3<S> w = omega;
  const detail::So3Coefficients<S> k = detail::so3_coefficients<S>(w.squaredNorm());
  const Eigen::Matrix3<S> w_hat = hat(w);
  return Eigen::Matrix3<S>::Identity() + k.a * w_hat + k.b * (w_hat * w_hat);
}

/// The rotation vector ω of a rotation R: exp_so3(ω) = R, with |ω| = θ ∈ [0, π].
/// At θ = π exactly, ω and −ω are both logarithms; either may be returned.
/// Precondition: R is a rotation (orthonormal, det +1) to within rounding; otherwise the result
/// is meaningless (possibly NaN). Accurate to a few eps everywhere, near 0 and near π included:
/// for θ > 2π/3 the axis comes from the symmetric part ½(R + Rᵀ) = cos θ I + (1 − cos θ) u uᵀ,
/// and only its sign from the skew part vee(as(R)) = sin θ u, which vanishes at π.
template <typename Derived>
Eigen::Vector3<typename Derived::Scalar> log_so3(const Eigen::MatrixBase<Derived>& rotation) {
  EIGEN_STATIC_ASSERT_MATRIX_SPECIFIC_SIZE(Derived, 3, 3);
  using S = typename Derived::Scalar;
  using std::atan2;
  using std::sqrt;
  const Eigen::Matrix3<S> r = rotation;
  const S cos_theta = (r.trace() - S(1)) / S(2);
  const Eigen::Vector3<S> s = vee(r);  // sin θ · u
  if (cos_theta < S(-0.5)) {
    // u uᵀ = (½(R + Rᵀ) − cos θ I) / (1 − cos θ); its largest diagonal entry u_k² is ≥ 1/3.
    const Eigen::Matrix3<S> uu =
        ((r + r.transpose()) / S(2) - cos_theta * Eigen::Matrix3<S>::Identity()) /
        (S(1) - cos_theta);
    Eigen::Index k = 0;
    if (uu(1, 1) > uu(k, k)) k = 1;
    if (uu(2, 2) > uu(k, k)) k = 2;
    const Eigen::Vector3<S> u = uu.col(k) / sqrt(uu(k, k));  // ±the axis
    // atan2(uᵀs, cos θ) u does not depend on the sign of u: the skew part s = sin θ · axis
    // settles it, as long as sin θ is not lost in rounding (at θ = π both answers are right).
    const S theta = atan2(u.dot(s), cos_theta);
    return theta * u;
  }
  const S sin_sq = s.squaredNorm();
  if (sin_sq < S(detail::kSmallAngleSq)) {
    // θ / sin θ = asin(x)/x = 1 + x²/6 + 3x⁴/40 + O(x⁶), x = sin θ (θ < 1e-3 here).
    return (S(1) + sin_sq / S(6) + S(3) * sin_sq * sin_sq / S(40)) * s;
  }
  const S sin_theta = sqrt(sin_sq);
  const S theta = atan2(sin_theta, cos_theta);
  return (theta / sin_theta) * s;
}

/// The right Jacobian J_r(ω) = I − ((1 − cos θ)/θ²) ω̂ + ((θ − sin θ)/θ³) ω̂² of exp_so3:
/// exp(ω + δ) = exp(ω) exp(J_r(ω) δ) + O(|δ|²). Defined for every ω.
template <typename Derived>
Eigen::Matrix3<typename Derived::Scalar> right_jacobian_so3(
    const Eigen::MatrixBase<Derived>& omega) {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, 3);
  using S = typename Derived::Scalar;
  const Eigen::Vector3<S> w = omega;
  const detail::So3Coefficients<S> k = detail::so3_coefficients<S>(w.squaredNorm());
  const Eigen::Matrix3<S> w_hat = hat(w);
  return Eigen::Matrix3<S>::Identity() - k.b * w_hat + k.c * (w_hat * w_hat);
}

/// The inverse of right_jacobian_so3(ω): I + ½ ω̂ + (1/θ² − (1 + cos θ)/(2θ sin θ)) ω̂².
/// Precondition: |ω| < 2π, where J_r is singular (logarithms have |ω| ≤ π).
template <typename Derived>
Eigen::Matrix3<typename Derived::Scalar> right_jacobian_inverse_so3(
    const Eigen::MatrixBase<Derived>& omega) {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, 3);
  using S = typename Derived::Scalar;
  const Eigen::Vector3<S> w = omega;
  const S d = detail::so3_inverse_coefficient<S>(w.squaredNorm());
  const Eigen::Matrix3<S> w_hat = hat(w);
  return Eigen::Matrix3<S>::Identity() + w_hat / S(2) + d * (w_hat * w_hat);
}

/// The left Jacobian J_l(ω) = J_r(−ω) = J_r(ω)ᵀ:
/// exp(ω + δ) = exp(J_l(ω) δ) exp(ω) + O(|δ|²). Defined for every ω.
template <typename Derived>
Eigen::Matrix3<typename Derived::Scalar> left_jacobian_so3(
    const Eigen::MatrixBase<Derived>& omega) {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, 3);
  using S = typename Derived::Scalar;
  const Eigen::Vector3<S> w = omega;
  const detail::So3Coefficients<S> k = detail::so3_coefficients<S>(w.squaredNorm());
  const Eigen::Matrix3<S> w_hat = hat(w);
  return Eigen::Matrix3<S>::Identity() + k.b * w_hat + k.c * (w_hat * w_hat);
}

/// The inverse of left_jacobian_so3(ω). Precondition: |ω| < 2π.
template <typename Derived>
Eigen::Matrix3<typename Derived::Scalar> left_jacobian_inverse_so3(
    const Eigen::MatrixBase<Derived>& omega) {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, 3);
  using S = typename Derived::Scalar;
  const Eigen::Vector3<S> w = omega;
  const S d = detail::so3_inverse_coefficient<S>(w.squaredNorm());
  const Eigen::Matrix3<S> w_hat = hat(w);
  return Eigen::Matrix3<S>::Identity() - w_hat / S(2) + d * (w_hat * w_hat);
}

/// True when m is a finite 3×3 rotation to within `tolerance`: every entry of mᵀm − I and
/// det(m) − 1 are at most `tolerance` in magnitude. For callers validating input (double or
/// float matrices, fixed 3×3 or dynamic size; a dynamic matrix of another size gives false).
template <typename Derived>
bool is_rotation(const Eigen::MatrixBase<Derived>& m, double tolerance = 1e-9) {
  using S = typename Derived::Scalar;
  static_assert(std::is_floating_point_v<S>, "is_rotation validates float/double matrices");
  if (m.rows() != 3 || m.cols() != 3 || !m.allFinite()) return false;
  const Eigen::Matrix3<S> r = m;
  const double orthonormality_error = static_cast<double>(
      (r.transpose() * r - Eigen::Matrix3<S>::Identity()).cwiseAbs().maxCoeff());
  const double determinant_error = std::abs(static_cast<double>(r.determinant()) - 1.0);
  return orthonormality_error <= tolerance && determinant_error <= tolerance;
}

}  // namespace vbic::geometry
