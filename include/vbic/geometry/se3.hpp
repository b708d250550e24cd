#pragma once
/// \file
/// The rigid-motion group SE(3): poses, twists, wrenches, exp/log, adjoints and frame changes.
///
/// Poses. X_AB (type Pose) is the pose of frame B in frame A: rotation R_AB and position p_AB
/// of B's origin in A (metres); it maps coordinates p_B to p_A = R_AB p_B + p_AB. Poses compose
/// as X_AC = X_AB * X_BC. (The port-Hamiltonian papers write X_AB as H_B^A.)
///
/// Twists and wrenches, angular part FIRST (the port-Hamiltonian order):
/// - a twist T = (ω; v) (rad/s; m/s) of a body expressed in frame A holds the body's angular
///   velocity and the velocity of the body-fixed point that is momentarily at A's origin, both in
///   A coordinates; hat_se3(T) = [ω̂ v; 0 0].
/// - a wrench W = (m; f) (N·m; N) expressed in A holds the moment about A's origin and the
///   force, in A coordinates. The power of W on T is Wᵀ T = m·ω + f·v (W), the same in every
///   frame: change_twist_frame() and change_wrench_frame() are dual to each other.
/// Twist and Wrench are one Eigen type: the name documents the meaning, it does not enforce it.
///
/// Scalars and cost: as in so3.hpp, templated for Ceres Jets; nothing is validated here.
/// Every function taking a Pose assumes X.linear() is a rotation (see is_rotation()) and that the
/// bottom row of X.matrix() is (0 0 0 1), which Eigen's Isometry mode keeps unless written to.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <type_traits>

#include "vbic/geometry/so3.hpp"

namespace vbic::geometry {

template <typename S>
using Twist = Eigen::Matrix<S, 6, 1>;  ///< (ω; v), angular first.
template <typename S>
using Wrench = Eigen::Matrix<S, 6, 1>;  ///< (m; f), angular first.
template <typename S>
using Pose = Eigen::Transform<S, 3, Eigen::Isometry>;  ///< X_AB: pose of B in A.
template <typename S>
using Matrix6 = Eigen::Matrix<S, 6, 6>;

using Twistd = Twist<double>;
using Wrenchd = Wrench<double>;
using Posed = Pose<double>;
using Matrix6d = Matrix6<double>;

/// The pose with rotation R_AB and position p_AB (metres). Precondition: R_AB is a rotation.
template <typename DerivedR, typename DerivedP>
Pose<typename DerivedR::Scalar> make_pose(const Eigen::MatrixBase<DerivedR>& R_AB,
                                          const Eigen::MatrixBase<DerivedP>& p_AB) {
  EIGEN_STATIC_ASSERT_MATRIX_SPECIFIC_SIZE(DerivedR, 3, 3);
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(DerivedP, 3);
  Pose<typename DerivedR::Scalar> X_AB = Pose<typename DerivedR::Scalar>::Identity();
  X_AB.linear() = R_AB;
  X_AB.translation() = p_AB;
  return X_AB;
}

/// X_BA = X_AB⁻¹ = (R_ABᵀ, −R_ABᵀ p_AB).
template <typename S>
Pose<S> inverse(const Pose<S>& X_AB) {
  const Eigen::Matrix3<S> R_BA = X_AB.linear().transpose();
  return make_pose(R_BA, -(R_BA * X_AB.translation()));
}

/// The 4×4 matrix [ω̂ v; 0 0] of a twist T = (ω; v).
template <typename Derived>
Eigen::Matrix4<typename Derived::Scalar> hat_se3(const Eigen::MatrixBase<Derived>& twist) {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, 6);
  Eigen::Matrix4<typename Derived::Scalar> m = Eigen::Matrix4<typename Derived::Scalar>::Zero();
  m.template topLeftCorner<3, 3>() = hat(twist.template head<3>());
  m.template topRightCorner<3, 1>() = twist.template tail<3>();
  return m;
}

/// The inverse of hat_se3(): (vee(top-left 3×3); top-right 3×1). The bottom row is ignored and
/// a top-left block that is not skew-symmetric contributes its skew part (see vee()).
template <typename Derived>
Twist<typename Derived::Scalar> vee_se3(const Eigen::MatrixBase<Derived>& m) {
  EIGEN_STATIC_ASSERT_MATRIX_SPECIFIC_SIZE(Derived, 4, 4);
  Twist<typename Derived::Scalar> twist;
  twist.template head<3>() = vee(m.template topLeftCorner<3, 3>());
  twist.template tail<3>() = m.template topRightCorner<3, 1>();
  return twist;
}

/// exp(hat_se3(T)) = (exp_so3(ω), V(ω) v), with V = left_jacobian_so3. Defined for every T; a
/// constant twist T (in A, A fixed) applied for unit time moves a body from X_AB to
/// exp_se3(T) * X_AB.
template <typename Derived>
Pose<typename Derived::Scalar> exp_se3(const Eigen::MatrixBase<Derived>& twist) {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, 6);
  using S = typename Derived::Scalar;
  const Twist<S> t = twist;
  const Eigen::Vector3<S> w = t.template head<3>();
  const detail::So3Coefficients<S> k = detail::so3_coefficients<S>(w.squaredNorm());
  const Eigen::Matrix3<S> w_hat = hat(w);
  const Eigen::Matrix3<S> w_hat_sq = w_hat * w_hat;
  const Eigen::Matrix3<S> I = Eigen::Matrix3<S>::Identity();
  const Eigen::Matrix3<S> R = I + k.a * w_hat + k.b * w_hat_sq;
  const Eigen::Matrix3<S> V = I + k.b * w_hat + k.c * w_hat_sq;
  return make_pose(R, V * t.template tail<3>());
}

/// The twist T with exp_se3(T) = X and |ω| ∈ [0, π]: ω = log_so3(R), v = V(ω)⁻¹ p.
/// At a rotation angle of exactly π, two logarithms exist and either may be returned.
/// Precondition: X.linear() is a rotation (see log_so3()).
template <typename S>
Twist<S> log_se3(const Pose<S>& X) {
  Twist<S> t;
  const Eigen::Vector3<S> w = log_so3(X.linear());
  t.template head<3>() = w;
  t.template tail<3>() = left_jacobian_inverse_so3(w) * X.translation();
  return t;
}

/// Ad_X = [R 0; p̂R R], the 6×6 map of twists in (ω; v) order: exp(Ad_X T) = X exp(T) X⁻¹.
template <typename S>
Matrix6<S> adjoint(const Pose<S>& X_AB) {
  const Eigen::Matrix3<S> R = X_AB.linear();
  Matrix6<S> ad_x;
  ad_x.template topLeftCorner<3, 3>() = R;
  ad_x.template topRightCorner<3, 3>().setZero();
  ad_x.template bottomLeftCorner<3, 3>() = hat(X_AB.translation()) * R;
  ad_x.template bottomRightCorner<3, 3>() = R;
  return ad_x;
}

/// Ad_{X⁻¹} = (Ad_X)⁻¹ = [Rᵀ 0; −Rᵀp̂ Rᵀ], without forming X⁻¹ or inverting a 6×6 matrix.
template <typename S>
Matrix6<S> adjoint_inverse(const Pose<S>& X_AB) {
  const Eigen::Matrix3<S> Rt = X_AB.linear().transpose();
  Matrix6<S> ad_x;
  ad_x.template topLeftCorner<3, 3>() = Rt;
  ad_x.template topRightCorner<3, 3>().setZero();
  ad_x.template bottomLeftCorner<3, 3>() = -(Rt * hat(X_AB.translation()));
  ad_x.template bottomRightCorner<3, 3>() = Rt;
  return ad_x;
}

/// ad_T = [ω̂ 0; v̂ ω̂], the Lie bracket as a matrix: ad_{T1} T2 = vee_se3([T̂1, T̂2]) for the
/// commutator [A, B] = AB − BA; also d/dε Ad_{exp(εT)} at ε = 0.
template <typename Derived>
Matrix6<typename Derived::Scalar> ad(const Eigen::MatrixBase<Derived>& twist) {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, 6);
  using S = typename Derived::Scalar;
  const Eigen::Matrix3<S> w_hat = hat(twist.template head<3>());
  Matrix6<S> m;
  m.template topLeftCorner<3, 3>() = w_hat;
  m.template topRightCorner<3, 3>().setZero();
  m.template bottomLeftCorner<3, 3>() = hat(twist.template tail<3>());
  m.template bottomRightCorner<3, 3>() = w_hat;
  return m;
}

/// The same twist expressed in A instead of B: T_A = Ad_{X_AB} T_B, i.e. ω_A = R_AB ω_B and
/// v_A = R_AB v_B + p_AB × ω_A (the velocity moves from B's origin to A's).
template <typename S, typename Derived>
Twist<S> change_twist_frame(const Pose<S>& X_AB, const Eigen::MatrixBase<Derived>& T_B) {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, 6);
  static_assert(std::is_same_v<S, typename Derived::Scalar>, "pose and twist scalars differ");
  const Eigen::Matrix3<S> R = X_AB.linear();
  const Eigen::Vector3<S> p = X_AB.translation();
  Twist<S> T_A;
  T_A.template head<3>() = R * T_B.template head<3>();
  const Eigen::Vector3<S> w_A = T_A.template head<3>();
  T_A.template tail<3>() = R * T_B.template tail<3>() + p.cross(w_A);
  return T_A;
}

/// The same wrench expressed in B instead of A: W_B = Ad_{X_AB}ᵀ W_A, i.e.
/// f_B = R_ABᵀ f_A and m_B = R_ABᵀ (m_A − p_AB × f_A) (the moment moves to B's origin).
/// Dual to change_twist_frame(): W_Bᵀ T_B = W_Aᵀ T_A for T_A = Ad_{X_AB} T_B.
template <typename S, typename Derived>
Wrench<S> change_wrench_frame(const Pose<S>& X_AB, const Eigen::MatrixBase<Derived>& W_A) {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, 6);
  static_assert(std::is_same_v<S, typename Derived::Scalar>, "pose and wrench scalars differ");
  const Eigen::Matrix3<S> Rt = X_AB.linear().transpose();
  const Eigen::Vector3<S> p = X_AB.translation();
  const Eigen::Vector3<S> f_A = W_A.template tail<3>();
  const Eigen::Vector3<S> m_A = W_A.template head<3>();
  Wrench<S> W_B;
  W_B.template head<3>() = Rt * (m_A - p.cross(f_A));
  W_B.template tail<3>() = Rt * f_A;
  return W_B;
}

}  // namespace vbic::geometry
