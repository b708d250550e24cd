#include "vbic/autonomy/visual_inertial_estimator.hpp"

#include "vbic/geometry/so3.hpp"

#include <cmath>
#include <stdexcept>

namespace vbic::autonomy {

void VisualInertialParams::validate() const {
  const bool ok = std::isfinite(position_frequency_radps) && position_frequency_radps > 0 && std::isfinite(position_damping) &&
                  position_damping > 0 && std::isfinite(attitude_gain) && attitude_gain > 0 && attitude_gain <= 1 &&
                  std::isfinite(bias_frequency_radps) && bias_frequency_radps >= 0 &&
                  std::isfinite(gravity_mps2) && std::isfinite(history_s) && history_s > 0;
  if (!ok) {
    throw std::invalid_argument("VisualInertialParams: gains must be > 0 (attitude_gain ≤ 1, bias_frequency_radps ≥ 0), all finite");
  }
}

VisualInertialEstimator::VisualInertialEstimator(const robot::BodyState& initial, double t_s, const VisualInertialParams& params)
    : params_(params) {
  params_.validate();
  if (!initial.X_WB.matrix().allFinite() || !initial.V_B.allFinite() || !std::isfinite(t_s)) {
    throw std::invalid_argument("VisualInertialEstimator: the initial state must be finite");
  }
  now_.t = t_s;
  now_.p_W = initial.X_WB.translation();
  now_.R_WB = initial.X_WB.linear();
  now_.v_W = now_.R_WB * initial.V_B.tail<3>();
  now_.omega_B = initial.V_B.head<3>();
  history_.push_back(now_);
}

void VisualInertialEstimator::set_imu_biases(const Eigen::Vector3d& gyro_B, const Eigen::Vector3d& accel_B) {
  if (!gyro_B.allFinite() || !accel_B.allFinite()) {
    throw std::invalid_argument("VisualInertialEstimator::set_imu_biases: biases must be finite");
  }
  gyro_bias_B_ = gyro_B;
  accel_bias_B_ = accel_B;
}

void VisualInertialEstimator::propagate(const robot::ImuSample& imu, double dt_s) {
  if (!(std::isfinite(dt_s) && dt_s > 0) || !imu.gyro_B.allFinite() || !imu.accel_B.allFinite()) {
    throw std::invalid_argument("VisualInertialEstimator::propagate: needs a finite sample and dt > 0");
  }
  // Strapdown: attitude by the gyro's rotation over the step, velocity by the specific force
  // turned to W plus gravity, position by the mean velocity.
  const Eigen::Vector3d gyro_B = imu.gyro_B - gyro_bias_B_;
  const Eigen::Vector3d a_W =
      now_.R_WB * (imu.accel_B - accel_bias_B_ - residual_accel_bias_B_) - Eigen::Vector3d(0, 0, params_.gravity_mps2);
  now_.p_W += dt_s * now_.v_W + 0.5 * dt_s * dt_s * a_W;
  now_.v_W += dt_s * a_W;
  now_.R_WB = now_.R_WB * geometry::exp_so3(Eigen::Vector3d(dt_s * gyro_B));
  now_.omega_B = gyro_B;
  now_.t += dt_s;
  history_.push_back(now_);
  while (history_.size() > 2 && history_.front().t < now_.t - params_.history_s) history_.pop_front();
}

bool VisualInertialEstimator::correct(double t_measured_s, const geometry::Posed& X_WB_measured, double period_s) {
  if (!X_WB_measured.matrix().allFinite() || !std::isfinite(t_measured_s) || !(std::isfinite(period_s) && period_s > 0)) {
    throw std::invalid_argument("VisualInertialEstimator::correct: needs a finite pose, time and period > 0");
  }
  if (history_.empty() || t_measured_s < history_.front().t - 1e-9 || t_measured_s > now_.t + 1e-9) return false;
  std::size_t k = 0;
  while (k + 1 < history_.size() && history_[k + 1].t <= t_measured_s + 1e-12) ++k;
  const Entry& then = history_[k];
  const Eigen::Vector3d dp = X_WB_measured.translation() - then.p_W;
  const Eigen::Vector3d dtheta = geometry::log_so3(Eigen::Matrix3d(then.R_WB.transpose() * X_WB_measured.linear()));
  // A third-order correction of the position error, discretised at the pose rate: position,
  // velocity and the residual acceleration in B, with the gains of
  // (s² + 2ζωs + ω²)(s + ω_b) = s³ + k₁s² + k₂s + k₃.
  const double w = params_.position_frequency_radps, two_zeta_w = 2.0 * params_.position_damping * w;
  const double w_b = params_.bias_frequency_radps;
  const double k_p = std::min(1.0, (two_zeta_w + w_b) * period_s);
  const double k_v = (w * w + two_zeta_w * w_b) * period_s;
  const double k_b = w * w * w_b * period_s;
  // The estimate lags the measurement by dp: it needs more acceleration along dp, so less bias.
  residual_accel_bias_B_ -= k_b * (then.R_WB.transpose() * dp);
  const Eigen::Matrix3d turn = geometry::exp_so3(Eigen::Vector3d(params_.attitude_gain * dtheta));
  // The same shift applies to the present and to the history after t_m, so a later pose with
  // a longer latency is compared with corrected estimates.
  auto apply = [&](Entry& e) {
    e.p_W += k_p * dp;
    e.v_W += k_v * dp;
    e.R_WB = e.R_WB * turn;
  };
  for (std::size_t j = k; j < history_.size(); ++j) apply(history_[j]);
  apply(now_);
  return true;
}

robot::BodyState VisualInertialEstimator::estimate() const {
  robot::BodyState s;
  s.X_WB = geometry::make_pose(now_.R_WB, now_.p_W);
  s.V_B << now_.omega_B, now_.R_WB.transpose() * now_.v_W;
  return s;
}

}  // namespace vbic::autonomy
