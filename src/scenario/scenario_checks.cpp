// validate(): the checks of the scenario file's reader, on a ScenarioFile made or changed in code.
#include "scenario_rules.hpp"

#include "vbic/geometry/so3.hpp"
#include "vbic/planning/directed_projection.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace vbic::scenario {
namespace {

using namespace detail;

// The checks of the parser, on a ScenarioFile made (or changed) in code: the same ranges, named
// by dotted key instead of by line.
class ScenarioChecker {
 public:
  explicit ScenarioChecker(const ScenarioFile& s) : s_(s) {}

  void run() const {
    const ScenarioFile& s = s_;
    if (s.target.mesh.empty()) fail("target.mesh", "expected a mesh file, got none");
    ranged("target.scale", s.target.scale, kMeshScale);
    pose("target.pose", s.target.X_WT);
    position("target.bounding_box.centre", s.target.box_centre_W);
    if (!(s.target.box_size.allFinite() && s.target.box_size.minCoeff() > 0 && s.target.box_size.maxCoeff() <= kMaxBoxSize_m)) {
      fail("target.bounding_box.size", "expected three numbers in (0, " + shortest(kMaxBoxSize_m) + "] m, got " +
                                           vector_text(s.target.box_size));
    }
    positive("target.stiffness_N_per_m", s.target.stiffness_N_per_m);
    non_negative("target.damping_N_s_per_m", s.target.damping_N_s_per_m);
    non_negative("target.friction", s.target.friction);

    positive("robot.mass_kg", s.robot.mass_kg);
    if (!(std::abs(s.robot.tilt_deg) < kMaxTilt_deg)) fail("robot.tilt_deg", "expected |tilt| < " + shortest(kMaxTilt_deg) + ", got " + shortest(s.robot.tilt_deg));
    positive("robot.tool_length_m", s.robot.tool_length_m);
    positive("robot.max_thrust_N", s.robot.max_thrust_N);
    position("robot.start_position", s.robot.start_position_W);
    finite("robot.start_yaw_deg", s.robot.start_yaw_deg);

    ranged("gains.control_rate_hz", s.gains.control_rate_hz, kControlRate);
    positive("gains.free_flight_N_per_m", s.gains.free_flight_N_per_m);
    positive("gains.rotational_N_m_per_rad", s.gains.rotational_N_m_per_rad);
    positive("gains.normal_N_per_m", s.gains.normal_N_per_m);
    positive("gains.tangential_N_per_m", s.gains.tangential_N_per_m);
    positive("gains.tank_initial_J", s.gains.tank.initial_J);
    positive("gains.tank_min_J", s.gains.tank.min_J);
    positive("gains.tank_max_J", s.gains.tank.max_J);
    if (!(s.gains.tank.min_J <= s.gains.tank.initial_J && s.gains.tank.initial_J <= s.gains.tank.max_J)) {
      fail("gains", "expected tank_min_J <= tank_initial_J <= tank_max_J, got " + std::to_string(s.gains.tank.min_J) + ", " +
                        std::to_string(s.gains.tank.initial_J) + ", " + std::to_string(s.gains.tank.max_J));
    }

    named("camera.mode", s.camera.mode, perception::parse_camera_kind);
    named("camera.renderer", s.camera.renderer, render::parse_renderer_backend);
    whole("camera.anisotropy", s.camera.anisotropy, kAnisotropy);
    whole("camera.width", s.camera.width, kImageSide);
    whole("camera.height", s.camera.height, kImageSide);
    positive("camera.hfov_deg", s.camera.hfov_deg);
    if (!(s.camera.hfov_deg < kMaxHfov_deg)) fail("camera.hfov_deg", "expected < " + shortest(kMaxHfov_deg) + ", got " + shortest(s.camera.hfov_deg));
    positive("camera.baseline_m", s.camera.baseline_m);
    ranged("camera.rate_hz", s.camera.rate_hz, kCameraRate);
    pose("camera.mount", s.camera.X_BC);
    non_negative("camera.image_noise_sigma", s.camera.image_noise_sigma);

    ranged("scan.standoff_m", s.scan.standoff_m, kStandoff);
    positive("scan.arc_deg", s.scan.arc_deg);
    if (!(s.scan.arc_deg <= kMaxArc_deg)) fail("scan.arc_deg", "expected at most " + shortest(kMaxArc_deg) + ", got " + shortest(s.scan.arc_deg));
    whole("scan.passes", s.scan.passes, kPasses);
    ranged("scan.speed_mps", s.scan.speed_mps, kScanSpeed);

    position("curve.origin", s.curve.origin_W);
    if (!(s.curve.direction_W.allFinite() && s.curve.direction_W.norm() >= 1e-9)) {
      fail("curve.direction", "expected a finite non-zero vector, got " + vector_text(s.curve.direction_W));
    }
    if (s.curve.up_W && !s.curve.up_W->allFinite()) fail("curve.up", "expected three finite numbers, got " + vector_text(*s.curve.up_W));
    whole("curve.samples", s.curve.samples, kSamples);
    finite("curve.roll_deg", s.curve.roll_deg);
    ranged("curve.max_tilt_deg", s.curve.max_tilt_deg, kMaxTilt);
    ranged("curve.max_normal_sigma_deg", s.curve.max_normal_sigma_deg, kMaxNormalSigma);
    named("curve.method", s.curve.method, planning::parse_projection_method);
    non_negative("curve.smoothing_m", s.curve.smoothing_m);
    non_negative("curve.bridge_gaps_m", s.curve.bridge_gaps_m);

    non_negative("force.start_N", s.force.start_N);
    non_negative("force.end_N", s.force.end_N);

    ranged("timing.slide_speed_mps", s.timing.slide_speed_mps, kSlideSpeed);
    ranged("timing.max_accel_mps2", s.timing.max_accel_mps2, kMaxAccel);
    ranged("timing.approach_speed_mps", s.timing.approach_speed_mps, kApproachSpeed);
    ranged("timing.touch_speed_mps", s.timing.touch_speed_mps, kTouchSpeed);
    ranged("timing.force_rise_s", s.timing.force_rise_s, kForceRise);

    named("state_source", s.state_source, autonomy::parse_state_source);

    non_negative("noise.mocap_position_m", s.noise.mocap_position_m);
    non_negative("noise.mocap_attitude_rad", s.noise.mocap_attitude_rad);
    non_negative("noise.mocap_latency_s", s.noise.mocap_latency_s);
    non_negative("noise.wind_gust_N", s.noise.wind_gust_N);
    if (s.noise.wind_gust_N > kMaxWindGust_N) fail("noise.wind_gust_N", "expected at most " + shortest(kMaxWindGust_N) + " N");
    non_negative("noise.imu_accel_bias_mps2", s.noise.imu_accel_bias_mps2);
    non_negative("noise.imu_gyro_bias_radps", s.noise.imu_gyro_bias_radps);
    non_negative("noise.vision_latency_s", s.noise.vision_latency_s);
    ranged("gains.force_feedback_hz", s.gains.force_feedback.bandwidth_hz, kForceFeedbackBandwidth);
    ranged("noise.force_sensor_noise_N", s.noise.force_sensor_noise_N, kForceSensorNoise);
    ranged("noise.force_sensor_bias_N", s.noise.force_sensor_bias_N, kForceSensorNoise);
    ranged("noise.force_sensor_bandwidth_hz", s.noise.force_sensor_bandwidth_hz, kForceSensorBandwidth);
    if (s.noise.vision_latency_s > kMaxVisionLatency_s) {
      fail("noise.vision_latency_s", "expected at most " + shortest(kMaxVisionLatency_s) + " s");
    }

    try {
      (void)parse_plant_preset(s.plant.preset);
    } catch (const std::invalid_argument& e) {
      fail("plant.preset", e.what());
    }
    ranged("plant.mass_error", s.plant.mass_error, kPlantRelative);
    ranged("plant.inertia_error", s.plant.inertia_error, kPlantRelative);
    ranged("plant.com_offset_m", s.plant.com_offset_m, kPlantOffset);
    ranged("plant.rotor_tilt_deg", s.plant.rotor_tilt_deg, kPlantTilt);
    ranged("plant.rotor_position_m", s.plant.rotor_position_m, kPlantOffset);
    ranged("plant.thrust_coefficient_error", s.plant.thrust_coefficient_error, kPlantRelative);
    ranged("plant.drag_coefficient_error", s.plant.drag_coefficient_error, kPlantRelative);
    ranged("plant.motor_time_constant_error", s.plant.motor_time_constant_error, kPlantRelative);
    ranged("plant.idle_thrust_N", s.plant.idle_thrust_N, kPlantThrust);
    ranged("plant.max_thrust_N", s.plant.max_thrust_N, kPlantThrust);
    ranged("plant.max_thrust_rate_N_per_s", s.plant.max_thrust_rate_N_per_s, kPlantThrustRate);
    if (const auto problem = plant_problem(s)) fail(problem->key, problem->message);

    if (const auto problem = flight_problem(s)) fail(problem->key, problem->message);
    if (const auto problem = curve_problem(s)) fail(problem->key, problem->message);
  }

 private:
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw std::invalid_argument("scenario '" + s_.path.string() + "': '" + key + "': " + what);
  }
  void finite(const std::string& key, double v) const {
    if (!std::isfinite(v)) fail(key, "expected a finite number, got " + shortest(v));
  }
  void positive(const std::string& key, double v) const {
    if (!(std::isfinite(v) && v > 0)) fail(key, "expected a finite number > 0, got " + shortest(v));
  }
  void non_negative(const std::string& key, double v) const {
    if (!(std::isfinite(v) && v >= 0)) fail(key, "expected a finite number >= 0, got " + shortest(v));
  }
  void ranged(const std::string& key, double v, const Range& range) const {
    if (!(v >= range.lo && v <= range.hi)) {
      fail(key, "expected a number in [" + shortest(range.lo) + ", " + shortest(range.hi) + "] " + range.unit + ", got " +
                    shortest(v));
    }
  }
  void whole(const std::string& key, int v, const WholeRange& range) const {
    if (v < range.lo || v > range.hi) {
      fail(key, "expected a whole number in [" + std::to_string(range.lo) + ", " + std::to_string(range.hi) + "], got " +
                    std::to_string(v));
    }
  }
  /// A choice made in code is one its owner names (an enum cast from a bad number is not).
  template <typename T, typename Parse>
  void named(const std::string& key, T value, Parse parse) const {
    const std::string name(to_string(value));
    try {
      if (parse(name) == value) return;
    } catch (const std::invalid_argument&) {
    }
    fail(key, "expected one of its owner's names, got the value " + std::to_string(static_cast<int>(value)));
  }
  void position(const std::string& key, const Eigen::Vector3d& p) const {
    if (!(p.allFinite() && p.cwiseAbs().maxCoeff() <= kMaxPosition_m)) {
      fail(key, "expected coordinates within ±" + shortest(kMaxPosition_m) + " m, got " + vector_text(p));
    }
  }
  void pose(const std::string& key, const geometry::Posed& X) const {
    if (!X.matrix().allFinite() || !geometry::is_rotation(Eigen::Matrix3d(X.linear()), 1e-6)) {
      fail(key, "expected a finite rigid motion (a rotation orthonormal to 1e-6)");
    }
    position(key + ".position", X.translation());
  }

  const ScenarioFile& s_;
};


}  // namespace

void validate(const ScenarioFile& scenario) { ScenarioChecker(scenario).run(); }

}  // namespace vbic::scenario
