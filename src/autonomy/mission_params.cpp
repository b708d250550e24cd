#include "vbic/autonomy/mission_params.hpp"

#include "vbic/geometry/so3.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace vbic::autonomy {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& expected) {
  throw std::invalid_argument("MissionParams: " + field + " must be " + expected);
}

void check_positive(const std::string& field, double v, double max = 1e6) {
  if (!(std::isfinite(v) && v > 0 && v <= max)) fail(field, "finite, > 0 and <= " + std::to_string(max) + ", got " + std::to_string(v));
}

void check_non_negative(const std::string& field, double v, double max = 1e6) {
  if (!(std::isfinite(v) && v >= 0 && v <= max)) fail(field, "finite, >= 0 and <= " + std::to_string(max) + ", got " + std::to_string(v));
}

void check_rigid(const std::string& field, const geometry::Posed& X) {
  if (!X.matrix().allFinite() || !geometry::is_rotation(Eigen::Matrix3d(X.linear())) ||
      X.translation().cwiseAbs().maxCoeff() > 1e6) {
    fail(field, "a finite rigid motion within ±1e6 m");
  }
}

void check_vector(const std::string& field, const Eigen::Vector3d& v) {
  if (!v.allFinite() || v.cwiseAbs().maxCoeff() > 1e6) fail(field, "finite within ±1e6 m");
}

}  // namespace

void MissionParams::validate() const {
  check_positive("gravity_mps2", gravity_mps2, 100);
  check_rigid("X_WB_start", X_WB_start);
  if (compute_threads < 0 || compute_threads > 256) fail("compute_threads", "within [0, 256], got " + std::to_string(compute_threads));
  if (!(std::isfinite(control_rate_hz) && control_rate_hz >= 10 && control_rate_hz <= 2000)) {
    fail("control_rate_hz", "within [10, 2000] Hz, got " + std::to_string(control_rate_hz));
  }
  tank.validate();
  force_feedback.validate();
  check_non_negative("force_sensor_noise_N", force_sensor_noise_N, 100);
  check_non_negative("state_noise.position_m", state_noise.position_m, 10);
  check_non_negative("state_noise.attitude_rad", state_noise.attitude_rad, 10);
  check_non_negative("state_noise.linear_velocity_mps", state_noise.linear_velocity_mps, 100);
  check_non_negative("state_noise.angular_velocity_radps", state_noise.angular_velocity_radps, 100);
  camera.calibration.validate();
  check_rigid("camera.X_BC", camera.X_BC);
  check_positive("camera.rate_hz", camera.rate_hz, 1000);
  check_vector("box_centre_W", box_centre_W);
  if (!box_size.allFinite() || box_size.minCoeff() <= 0 || box_size.maxCoeff() > 1e6) fail("box_size", "finite and > 0 on every axis");
  scan.validate();
  check_vector("curve.origin_W", curve.origin_W);
  if (!curve.direction_W.allFinite() || curve.direction_W.norm() < 1e-9) fail("curve.direction_W", "a finite, non-zero direction");
  if (curve.up_W && (!curve.up_W->allFinite() || curve.up_W->norm() < 1e-9)) fail("curve.up_W", "a finite, non-zero direction");
  if (curve.samples < 2 || curve.samples > 100000) fail("curve.samples", "within [2, 100000], got " + std::to_string(curve.samples));
  (void)planning::make_curve(curve.spec, curve.polyline);  // throws naming what is wrong with the spec
  check_non_negative("curve.smoothing_m", curve.smoothing_m);
  check_non_negative("curve.bridge_gaps_m", curve.bridge_gaps_m);
  if (!std::isfinite(curve.roll_deg)) fail("curve.roll_deg", "finite");
  check_non_negative("curve.max_tilt_deg", curve.max_tilt_deg, 30);
  if (!(curve.max_normal_sigma_deg > 0 && curve.max_normal_sigma_deg <= 90)) {
    throw std::invalid_argument("MissionParams: curve.max_normal_sigma_deg must be in (0, 90], got " +
                                std::to_string(curve.max_normal_sigma_deg));
  }
  check_non_negative("force_start_N", force_start_N, 1e4);
  check_non_negative("force_end_N", force_end_N, 1e4);
  check_positive("timing.slide_speed_mps", timing.slide_speed_mps, 100);
  check_positive("timing.max_accel_mps2", timing.max_accel_mps2, 1e3);
  check_positive("timing.approach_speed_mps", timing.approach_speed_mps, 100);
  check_positive("timing.touch_speed_mps", timing.touch_speed_mps, 100);
  check_positive("timing.force_rise_s", timing.force_rise_s, 1e4);
  check_non_negative("friction", friction, 10);
  check_non_negative("wind_gust_N", wind_gust_N, 1e4);
  check_non_negative("vision_latency_s", vision_latency_s, 10);
}

}  // namespace vbic::autonomy
