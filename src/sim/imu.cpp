#include "vbic/sim/imu.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace vbic::sim {

void ImuParams::validate() const {
  const std::pair<double, const char*> fields[] = {{gyro_noise_density, "gyro_noise_density"},
                                                   {accel_noise_density, "accel_noise_density"},
                                                   {gyro_bias_std, "gyro_bias_std"},
                                                   {accel_bias_std, "accel_bias_std"},
                                                   {gravity_mps2, "gravity_mps2"}};
  for (const auto& [v, name] : fields) {
    if (!(std::isfinite(v) && v >= 0)) {
      throw std::invalid_argument(std::string("ImuParams: ") + name + " must be finite and >= 0, got " + std::to_string(v));
    }
  }
}

Imu::Imu(const ImuParams& params) : params_(params), rng_(params.seed) {
  params_.validate();
  auto draw = [this](double sigma) { return Eigen::Vector3d(sigma * normal_(rng_), sigma * normal_(rng_), sigma * normal_(rng_)); };
  gyro_bias_ = draw(params_.gyro_bias_std);
  accel_bias_ = draw(params_.accel_bias_std);
}

ImuSample Imu::measure(double t_s, const BodyState& truth, double dt_s) {
  // 1/dt must be finite too: a denormal dt makes the noise's σ = N √(1/dt) infinite.
  if (!(std::isfinite(dt_s) && dt_s > 0 && std::isfinite(1.0 / dt_s))) {
    throw std::invalid_argument("Imu::measure: dt_s must be finite and > 0 (1/dt_s finite), got " + std::to_string(dt_s));
  }
  if (!std::isfinite(t_s)) throw std::invalid_argument("Imu::measure: t_s must be finite");
  if (!truth.X_WB.matrix().allFinite() || !truth.V_B.allFinite()) {
    throw std::invalid_argument("Imu::measure: the truth state must be finite");
  }
  const Eigen::Matrix3d R_WB = truth.X_WB.linear();
  const Eigen::Vector3d v_W = R_WB * truth.V_B.tail<3>();
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();
  if (has_previous_) a_W = (v_W - previous_v_W_) / dt_s;
  previous_v_W_ = v_W;
  has_previous_ = true;
  // White noise of density N has σ = N √(rate) per sample.
  const double rate_root = std::sqrt(1.0 / dt_s);
  auto noise = [&](double density) -> Eigen::Vector3d {  // a plain vector, not an expression of a temporary
    const double sigma = density * rate_root;
    return Eigen::Vector3d(sigma * normal_(rng_), sigma * normal_(rng_), sigma * normal_(rng_));
  };
  ImuSample s;
  s.time_s = t_s;
  s.gyro_B = truth.V_B.head<3>() + gyro_bias_ + noise(params_.gyro_noise_density);
  s.accel_B = R_WB.transpose() * (a_W + Eigen::Vector3d(0, 0, params_.gravity_mps2)) + accel_bias_ +
              noise(params_.accel_noise_density);
  return s;
}

}  // namespace vbic::sim
