#include "vbic/autonomy/visual_inertial_estimator.hpp"

#include "vbic/geometry/so3.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace vbic::autonomy {

void VisualInertialParams::validate() const {
  const auto require = [](bool ok, const char* name, double v, const char* expected) {
    if (!ok) {
      throw std::invalid_argument(std::string("VisualInertialParams: ") + name + " must be " + expected + ", got " +
                                  std::to_string(v));
    }
  };
  const auto finite = [](double v) { return std::isfinite(v); };
  require(finite(position_frequency_radps) && position_frequency_radps > 0, "position_frequency_radps",
          position_frequency_radps, "finite and > 0");
  require(finite(position_damping) && position_damping > 0, "position_damping", position_damping, "finite and > 0");
  require(finite(attitude_gain) && attitude_gain > 0 && attitude_gain <= 1, "attitude_gain", attitude_gain, "in (0, 1]");
  require(finite(bias_frequency_radps) && bias_frequency_radps >= 0, "bias_frequency_radps", bias_frequency_radps,
          "finite and >= 0");
  require(finite(gravity_mps2), "gravity_mps2", gravity_mps2, "finite");
  require(finite(history_s) && history_s > 0, "history_s", history_s, "finite and > 0");
}

namespace {
bool rigid(const geometry::Posed& X) {
  return X.matrix().allFinite() && geometry::is_rotation(Eigen::Matrix3d(X.linear()), 1e-6);
}
bool finite_state(const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Eigen::Matrix3d& R) {
  return p.allFinite() && v.allFinite() && R.allFinite();
}
}  // namespace

VisualInertialEstimator::VisualInertialEstimator(const robot::BodyState& initial, double t_s, const VisualInertialParams& params)
    : params_(params) {
  params_.validate();
  if (!rigid(initial.X_WB) || !initial.V_B.allFinite() || !std::isfinite(t_s)) {
    throw std::invalid_argument("VisualInertialEstimator: the initial state must be finite, X_WB a rigid motion");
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
  Entry next = now_;
  next.p_W += dt_s * now_.v_W + 0.5 * dt_s * dt_s * a_W;
  next.v_W += dt_s * a_W;
  next.R_WB = now_.R_WB * geometry::exp_so3(Eigen::Vector3d(dt_s * gyro_B));
  next.omega_B = gyro_B;
  next.t += dt_s;
  // Finite inputs of absurd size (DBL_MAX m/s² over 10 s) overflow the state: keep the old one.
  if (!finite_state(next.p_W, next.v_W, next.R_WB) || !std::isfinite(next.t)) {
    throw std::invalid_argument("VisualInertialEstimator::propagate: the state overflows with this sample and dt_s");
  }
  now_ = next;
  history_.push_back(now_);
  while (history_.size() > 2 && history_.front().t < now_.t - params_.history_s) history_.pop_front();
}

bool VisualInertialEstimator::correct(double t_measured_s, const geometry::Posed& X_WB_measured, double period_s) {
  if (!rigid(X_WB_measured) || !std::isfinite(t_measured_s) || !(std::isfinite(period_s) && period_s > 0)) {
    throw std::invalid_argument("VisualInertialEstimator::correct: needs a finite rigid pose, a finite time and period > 0");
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
  // Finite inputs of absurd size (a period of 1e300 s) overflow the correction: keep the state.
  if (!finite_state(now_.p_W + k_p * dp, now_.v_W + k_v * dp, now_.R_WB) ||
      !(residual_accel_bias_B_ - k_b * (then.R_WB.transpose() * dp)).allFinite()) {
    throw std::invalid_argument("VisualInertialEstimator::correct: the correction overflows (period_s " +
                                std::to_string(period_s) + ")");
  }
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
