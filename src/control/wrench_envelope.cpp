#include "vbic/control/wrench_envelope.hpp"

#include "vbic/control/allocation.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace vbic::control {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

}  // namespace

WrenchEnvelope::WrenchEnvelope(const robot::MultirotorDescription& robot, double gravity_mps2)
    : p_BE_(robot.tool.X_BE.translation()),
      mass_kg_(robot.mass_kg),
      gravity_(gravity_mps2),
      min_thrust_(robot.min_thrust_N),
      max_thrust_(robot.max_thrust_N) {
  if (!std::isfinite(gravity_mps2) || gravity_mps2 < 0 || gravity_mps2 > 1e3) {
    throw std::invalid_argument("WrenchEnvelope: expected gravity_mps2 in [0, 1000], got " + std::to_string(gravity_mps2));
  }
  const WrenchAllocator allocator(robot);  // validates the description and full actuation
  M_inv_ = Eigen::Matrix<double, 6, 6>(allocator.wrench_map()).inverse();
}

EnvelopeCheck WrenchEnvelope::check(const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& f_W, const Eigen::Vector3d& n_W,
                                    const EnvelopeUncertainty& unknowns) const {
  if (!R_WB.allFinite() || !(R_WB.transpose() * R_WB).isIdentity(1e-6) || std::abs(R_WB.determinant() - 1.0) > 1e-6) {
    throw std::invalid_argument("WrenchEnvelope::check: expected R_WB a finite rotation matrix");
  }
  if (!f_W.allFinite() || f_W.cwiseAbs().maxCoeff() > 1e6) {
    throw std::invalid_argument("WrenchEnvelope::check: expected a finite f_W within 1e6 N");
  }
  if (!n_W.allFinite() || std::abs(n_W.norm() - 1.0) > 1e-6) {
    throw std::invalid_argument("WrenchEnvelope::check: expected a unit normal n_W");
  }
  const auto bad = [](double v) { return !std::isfinite(v) || v < 0 || v > 1e6; };
  if (bad(unknowns.gust_std_N) || !(std::isfinite(unknowns.sigmas) && unknowns.sigmas >= 0 && unknowns.sigmas <= 10)) {
    throw std::invalid_argument("WrenchEnvelope::check: expected unknowns.gust_std_N in [0, 1e6] N and sigmas in [0, 10]");
  }
  const bool corrections = unknowns.correction_std_N.size() > 0;
  if (corrections && (unknowns.correction_std_N.size() != M_inv_.rows() || !unknowns.correction_std_N.allFinite() ||
                      unknowns.correction_std_N.minCoeff() < 0)) {
    throw std::invalid_argument("WrenchEnvelope::check: expected unknowns.correction_std_N empty or one finite σ >= 0 per rotor");
  }
  if (bad(unknowns.force_at_com_N) || bad(unknowns.friction_N)) {
    throw std::invalid_argument("WrenchEnvelope::check: expected unknowns.force_at_com_N and friction_N in [0, 1e6] N, got " +
                                std::to_string(unknowns.force_at_com_N) + ", " + std::to_string(unknowns.friction_N));
  }
  const Eigen::Matrix3d R_BW = R_WB.transpose();
  const Eigen::Vector3d f_tip_B = R_BW * f_W;
  Eigen::Matrix<double, 6, 1> W;
  W.head<3>() = p_BE_.cross(f_tip_B);
  W.tail<3>() = R_BW * Eigen::Vector3d(0, 0, mass_kg_ * gravity_) + f_tip_B;
  EnvelopeCheck out;
  out.thrusts_N = M_inv_ * W;
  Eigen::Matrix<double, 6, 3> J;
  J.topRows<3>() = skew(p_BE_);
  J.bottomRows<3>().setIdentity();
  const Eigen::Vector3d n_B = R_BW * n_W;
  const Eigen::Matrix3d P_t = Eigen::Matrix3d::Identity() - n_B * n_B.transpose();
  const Eigen::Matrix<double, 6, 3> friction_rows = M_inv_ * J;
  out.margin_N.resize(6);
  out.worst_margin_N = INFINITY;
  for (int i = 0; i < 6; ++i) {
    const double lower = out.thrusts_N[i] - min_thrust_, upper = max_thrust_ - out.thrusts_N[i];
    double shift = unknowns.force_at_com_N * M_inv_.row(i).tail<3>().norm() +
                   unknowns.friction_N * (P_t * friction_rows.row(i).transpose()).norm();
    if (unknowns.gust_std_N > 0 || corrections) {
      const double gust = unknowns.gust_std_N * M_inv_.row(i).tail<3>().norm();
      const double own = corrections ? unknowns.correction_std_N[i] : 0.0;
      shift += unknowns.sigmas * std::sqrt(gust * gust + own * own);
    }
    out.margin_N[i] = std::min(lower, upper) - shift;
    if (out.margin_N[i] < out.worst_margin_N) {
      out.worst_margin_N = out.margin_N[i];
      out.worst_rotor = i;
      out.worst_at_upper = upper < lower;
    }
  }
  return out;
}

Eigen::VectorXd WrenchEnvelope::correction_std_N(const ImpedanceGains& gains, const StateNoise& noise) const {
  gains.validate();
  for (const double s : {noise.position_m, noise.attitude_rad, noise.linear_velocity_mps, noise.angular_velocity_radps}) {
    if (!(std::isfinite(s) && s >= 0 && s <= 1e3)) {
      throw std::invalid_argument("WrenchEnvelope::correction_std_N: expected every noise σ in [0, 1000], got " + std::to_string(s));
    }
  }
  // The spring at E, linearised, in B's axes: f_B = −K_tB (δp − [p_BE]× δθ), m_B = p_BE × f_B − K_oB δθ.
  const Eigen::Matrix3d R_BE = gains.X_BE.linear();
  const Eigen::Matrix3d K_tB = R_BE * gains.stiffness.K_t * R_BE.transpose();
  const Eigen::Matrix3d K_oB = R_BE * gains.stiffness.K_o * R_BE.transpose();
  const Eigen::Matrix3d P = skew(gains.X_BE.translation());
  Eigen::Matrix<double, 6, 6> A;  // (δθ; δp) → (m_B; f_B)
  A.bottomLeftCorner<3, 3>() = K_tB * P;
  A.bottomRightCorner<3, 3>() = -K_tB;
  A.topLeftCorner<3, 3>() = P * K_tB * P - K_oB;
  A.topRightCorner<3, 3>() = -P * K_tB;
  Eigen::Matrix<double, 6, 1> pose_var, twist_var;
  pose_var << Eigen::Vector3d::Constant(noise.attitude_rad * noise.attitude_rad),
      Eigen::Vector3d::Constant(noise.position_m * noise.position_m);
  twist_var << Eigen::Vector3d::Constant(noise.angular_velocity_radps * noise.angular_velocity_radps),
      Eigen::Vector3d::Constant(noise.linear_velocity_mps * noise.linear_velocity_mps);
  const Eigen::Matrix<double, 6, 6> Sigma_W =
      A * pose_var.asDiagonal() * A.transpose() + gains.damping * twist_var.asDiagonal() * gains.damping.transpose();
  const Eigen::Matrix<double, 6, 6> Sigma_lambda = M_inv_ * Sigma_W * M_inv_.transpose();
  return Sigma_lambda.diagonal().cwiseMax(0.0).cwiseSqrt();
}

}  // namespace vbic::control
