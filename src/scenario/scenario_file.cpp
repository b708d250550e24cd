// Scenario files (docs/scenario.md). Every section is a map with a fixed set of keys; each value
// is checked where it is read, and errors name the key and the line.
#include "vbic/scenario/scenario_file.hpp"

#include "scenario_rules.hpp"
// io's YAML reader (private to src/, not installed): every value checked, each error at its line.
#include "../io/yaml_reader.hpp"

#include "vbic/planning/curve_plane.hpp"
#include "vbic/planning/curve_sampling.hpp"
#include "vbic/planning/curve_spec.hpp"
#include "vbic/planning/directed_projection.hpp"

#include <cmath>
#include <fstream>
#include <optional>
#include <numbers>
#include <sstream>

namespace vbic::scenario {

ScenarioFile::Camera::Camera() {
  // Looking along the boom (+x_B): x_C = −y_B, y_C = −z_B, z_C = x_B.
  X_BC = geometry::Posed::Identity();
  X_BC.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  X_BC.translation() = Eigen::Vector3d(0.15, 0.0, 0.08);
}

ScenarioFile::Plant ScenarioFile::Plant::realistic() {
  // A carbon-frame hexarotor of the paper's size, weighed and measured with care (docs/scenario.md).
  Plant p;
  p.preset = "realistic";
  p.mass_error = 0.05;
  p.inertia_error = 0.05;
  p.com_offset_m = 0.01;
  p.rotor_tilt_deg = 1.0;
  p.rotor_position_m = 0.003;
  p.thrust_coefficient_error = 0.05;
  p.drag_coefficient_error = 0.05;
  p.motor_time_constant_error = 0.2;
  p.idle_thrust_N = 0.5;
  p.max_thrust_N = 12.0;
  p.max_thrust_rate_N_per_s = 200.0;
  return p;
}

namespace {

using namespace detail;

class ScenarioParser : public io::detail::YamlReader {
 public:
  explicit ScenarioParser(std::filesystem::path path) : YamlReader("scenario", std::move(path)) {}

  /// Reads `key` of `map` into `value` when present, checking value > lower (or >= when `inclusive`).
  void positive(const YAML::Node& map, const char* key, double& value, bool allow_zero = false) const {
    if (const YAML::Node n = map[key]) {
      value = number(n, key);
      if (allow_zero ? value < 0 : value <= 0) {
        fail(n, std::string("'") + key + "': expected a number " + (allow_zero ? ">= 0" : "> 0") + ", got " + n.Scalar());
      }
    }
  }
  /// Reads `key` of `map` into `value` when present, checking lo <= value <= hi (`unit` for the message).
  void ranged(const YAML::Node& map, const char* key, double& value, const Range& range) const {
    if (const YAML::Node n = map[key]) {
      const double v = number(n, key);
      if (!(v >= range.lo && v <= range.hi)) {
        fail(n, std::string("'") + key + "': expected a number in [" + shortest(range.lo) + ", " + shortest(range.hi) +
                    "] " + range.unit + ", got " + n.Scalar());
      }
      value = v;
    }
  }
  /// A position in W: three numbers within ±kMaxPosition_m.
  Eigen::Vector3d position(const YAML::Node& node, const std::string& key) const {
    const Eigen::Vector3d p = vector<3>(node, key);
    if (p.cwiseAbs().maxCoeff() > kMaxPosition_m) {
      fail(node, "'" + key + "': expected coordinates within ±" + shortest(kMaxPosition_m) + " m, got " + vector_text(p));
    }
    return p;
  }
  /// A pose whose position is within ±kMaxPosition_m.
  geometry::Posed bounded_pose(const YAML::Node& node, const std::string& key) const {
    const geometry::Posed X = pose(node);
    if (X.translation().cwiseAbs().maxCoeff() > kMaxPosition_m) {
      fail(node["position"] ? node["position"] : node, "'" + key + ".position': expected coordinates within ±" +
                                                           shortest(kMaxPosition_m) + " m, got " + vector_text(X.translation()));
    }
    return X;
  }
  void any_number(const YAML::Node& map, const char* key, double& value) const {
    if (const YAML::Node n = map[key]) value = number(n, key);
  }
  void whole(const YAML::Node& map, const char* key, int& value, const WholeRange& range) const {
    if (const YAML::Node n = map[key]) {
      const double v = number(n, key);
      if (v != std::floor(v) || v < range.lo || v > range.hi) {
        fail(n, std::string("'") + key + "': expected a whole number in [" + std::to_string(range.lo) + ", " +
                    std::to_string(range.hi) + "], got " + n.Scalar());
      }
      value = static_cast<int>(v);
    }
  }
  /// Reads the name at `key` of `map` into `value` when present, through its owner's parser.
  template <typename T, typename Parse>
  void named(const YAML::Node& map, const char* key, T& value, Parse parse) const {
    if (const YAML::Node n = map[key]) {
      const std::string name = text(n, key);
      try {
        value = parse(name);
      } catch (const std::invalid_argument& e) {
        fail(n, std::string("'") + key + "': " + e.what());
      }
    }
  }
  Eigen::Vector3d required_vector(const YAML::Node& map, const char* key, const std::string& section) const {
    const YAML::Node n = map[key];
    if (!n) fail(map, section + ": missing '" + key + "'");
    return vector<3>(n, key);
  }

  void target(const YAML::Node& node, ScenarioFile::Target& t) const {
    check_map(node, "target", {"mesh", "scale", "pose", "bounding_box", "stiffness_N_per_m", "damping_N_s_per_m", "friction"});
    if (!node["mesh"]) fail(node, "target: missing 'mesh'");
    t.mesh = existing_file(node["mesh"], "mesh");
    ranged(node, "scale", t.scale, kMeshScale);
    if (const YAML::Node p = node["pose"]) t.X_WT = bounded_pose(p, "pose");
    const YAML::Node box = node["bounding_box"];
    if (!box) fail(node, "target: missing 'bounding_box' (its rough centre and size: all the robot is told)");
    check_map(box, "bounding_box", {"centre", "size"});
    if (!box["centre"]) fail(box, "bounding_box: missing 'centre'");
    t.box_centre_W = position(box["centre"], "centre");
    t.box_size = required_vector(box, "size", "bounding_box");
    if (!(t.box_size.minCoeff() > 0 && t.box_size.maxCoeff() <= kMaxBoxSize_m)) {
      fail(box["size"], "'size': expected three numbers in (0, " + shortest(kMaxBoxSize_m) + "] m, got " + vector_text(t.box_size));
    }
    positive(node, "stiffness_N_per_m", t.stiffness_N_per_m);
    positive(node, "damping_N_s_per_m", t.damping_N_s_per_m, true);
    positive(node, "friction", t.friction, true);
  }

  void robot(const YAML::Node& node, ScenarioFile::Robot& r) const {
    check_map(node, "robot", {"mass_kg", "tilt_deg", "tool_length_m", "max_thrust_N", "start_position", "start_yaw_deg"});
    positive(node, "mass_kg", r.mass_kg);
    any_number(node, "tilt_deg", r.tilt_deg);
    if (std::abs(r.tilt_deg) >= kMaxTilt_deg) fail(node["tilt_deg"], "'tilt_deg': expected |tilt| < " + shortest(kMaxTilt_deg));
    positive(node, "tool_length_m", r.tool_length_m);
    positive(node, "max_thrust_N", r.max_thrust_N);
    if (const YAML::Node p = node["start_position"]) r.start_position_W = position(p, "start_position");
    any_number(node, "start_yaw_deg", r.start_yaw_deg);
  }

  void gains(const YAML::Node& node, ScenarioFile::Gains& g) const {
    check_map(node, "gains", {"control_rate_hz", "free_flight_N_per_m", "rotational_N_m_per_rad", "normal_N_per_m",
                              "tangential_N_per_m", "tank_initial_J", "tank_min_J", "tank_max_J", "force_feedback",
                              "force_feedback_hz"});
    ranged(node, "control_rate_hz", g.control_rate_hz, kControlRate);
    positive(node, "free_flight_N_per_m", g.free_flight_N_per_m);
    positive(node, "rotational_N_m_per_rad", g.rotational_N_m_per_rad);
    positive(node, "normal_N_per_m", g.normal_N_per_m);
    positive(node, "tangential_N_per_m", g.tangential_N_per_m);
    positive(node, "tank_initial_J", g.tank.initial_J);
    positive(node, "tank_min_J", g.tank.min_J);
    positive(node, "tank_max_J", g.tank.max_J);
    if (const YAML::Node f = node["force_feedback"]) g.force_feedback.enabled = boolean(f, "force_feedback");
    ranged(node, "force_feedback_hz", g.force_feedback.bandwidth_hz, kForceFeedbackBandwidth);
    if (!(g.tank.min_J <= g.tank.initial_J && g.tank.initial_J <= g.tank.max_J)) {
      fail(node, "expected gains.tank_min_J <= tank_initial_J <= tank_max_J, got " + std::to_string(g.tank.min_J) + ", " +
                     std::to_string(g.tank.initial_J) + ", " + std::to_string(g.tank.max_J));
    }
  }

  void camera(const YAML::Node& node, ScenarioFile::Camera& c) const {
    check_map(node, "camera", {"mode", "width", "height", "hfov_deg", "baseline_m", "rate_hz", "mount", "image_noise_sigma",
                               "renderer", "anisotropy"});
    named(node, "mode", c.mode, perception::parse_camera_kind);
    named(node, "renderer", c.renderer, render::parse_renderer_backend);
    whole(node, "anisotropy", c.anisotropy, kAnisotropy);
    whole(node, "width", c.width, kImageSide);
    whole(node, "height", c.height, kImageSide);
    positive(node, "hfov_deg", c.hfov_deg);
    if (c.hfov_deg >= kMaxHfov_deg) fail(node["hfov_deg"], "'hfov_deg': expected < " + shortest(kMaxHfov_deg));
    positive(node, "baseline_m", c.baseline_m);
    ranged(node, "rate_hz", c.rate_hz, kCameraRate);
    if (const YAML::Node m = node["mount"]) c.X_BC = pose(m);
    positive(node, "image_noise_sigma", c.image_noise_sigma, true);
  }

  void scan(const YAML::Node& node, autonomy::ScanParams& s) const {
    check_map(node, "scan", {"standoff_m", "arc_deg", "passes", "speed_mps"});
    ranged(node, "standoff_m", s.standoff_m, kStandoff);
    positive(node, "arc_deg", s.arc_deg);
    if (s.arc_deg > kMaxArc_deg) fail(node["arc_deg"], "'arc_deg': expected at most " + shortest(kMaxArc_deg));
    whole(node, "passes", s.passes, kPasses);
    ranged(node, "speed_mps", s.speed_mps, kScanSpeed);
  }

  void curve(const YAML::Node& node, ScenarioFile::Curve& c) const {
    check_map(node, "curve", {"spec", "origin", "direction", "up", "samples", "roll_deg", "method", "smoothing_m",
                              "bridge_gaps_m", "max_tilt_deg", "max_normal_sigma_deg"});
    if (const YAML::Node s = node["spec"]) c.spec = text(s, "spec");
    if (!node["origin"]) fail(node, "curve: missing 'origin'");
    c.origin_W = position(node["origin"], "origin");
    if (const YAML::Node d = node["direction"]) c.direction_W = vector<3>(d, "direction");
    if (c.direction_W.norm() < 1e-9) fail(node["direction"], "'direction': expected a non-zero vector");
    if (const YAML::Node u = node["up"]) c.up_W = vector<3>(u, "up");
    whole(node, "samples", c.samples, kSamples);
    if (const YAML::Node r = node["roll_deg"]; r && r.IsScalar() && r.Scalar() == "free") {
      c.roll_free = true;
    } else if (r) {
      any_number(node, "roll_deg", c.roll_deg);
      c.roll_free = false;  // the user fixed it
    }
    ranged(node, "max_tilt_deg", c.max_tilt_deg, kMaxTilt);
    ranged(node, "max_normal_sigma_deg", c.max_normal_sigma_deg, kMaxNormalSigma);
    named(node, "method", c.method, planning::parse_projection_method);
    positive(node, "smoothing_m", c.smoothing_m, true);
    positive(node, "bridge_gaps_m", c.bridge_gaps_m, true);
  }

  void plant(const YAML::Node& node, ScenarioFile::Plant& p) const {
    check_map(node, "plant", {"preset", "mass_error", "inertia_error", "com_offset_m", "rotor_tilt_deg", "rotor_position_m",
                              "thrust_coefficient_error", "drag_coefficient_error", "motor_time_constant_error",
                              "idle_thrust_N", "max_thrust_N", "max_thrust_rate_N_per_s"});
    std::string preset = p.preset;
    named(node, "preset", preset, parse_plant_preset);
    if (preset == "realistic") p = ScenarioFile::Plant::realistic();  // the keys below override its values
    p.preset = preset;
    ranged(node, "mass_error", p.mass_error, kPlantRelative);
    ranged(node, "inertia_error", p.inertia_error, kPlantRelative);
    ranged(node, "com_offset_m", p.com_offset_m, kPlantOffset);
    ranged(node, "rotor_tilt_deg", p.rotor_tilt_deg, kPlantTilt);
    ranged(node, "rotor_position_m", p.rotor_position_m, kPlantOffset);
    ranged(node, "thrust_coefficient_error", p.thrust_coefficient_error, kPlantRelative);
    ranged(node, "drag_coefficient_error", p.drag_coefficient_error, kPlantRelative);
    ranged(node, "motor_time_constant_error", p.motor_time_constant_error, kPlantRelative);
    ranged(node, "idle_thrust_N", p.idle_thrust_N, kPlantThrust);
    ranged(node, "max_thrust_N", p.max_thrust_N, kPlantThrust);
    ranged(node, "max_thrust_rate_N_per_s", p.max_thrust_rate_N_per_s, kPlantThrustRate);
  }

  ScenarioFile scenario(const YAML::Node& root) const {
    if (!root.IsMap()) fail(root, "expected a map at the top level");
    check_map(root, "the scenario", {"description", "seed", "target", "robot", "gains", "camera", "scan", "mapping",
                                     "curve", "force", "timing", "state_source", "noise", "plant"});
    ScenarioFile s;
    s.path = path();
    if (const YAML::Node d = root["description"]) s.description = text(d, "description");
    if (const YAML::Node n = root["seed"]) {
      const double v = number(n, "seed");
      if (v < 0 || v != std::floor(v) || v > 9.0e15) fail(n, "'seed': expected a whole number >= 0");
      s.seed = static_cast<std::uint64_t>(v);
    }
    if (!root["target"]) fail(root, "missing 'target'");
    target(root["target"], s.target);
    if (const YAML::Node n = root["robot"]) robot(n, s.robot);
    if (const YAML::Node n = root["gains"]) gains(n, s.gains);
    if (const YAML::Node n = root["camera"]) camera(n, s.camera);
    if (const YAML::Node n = root["scan"]) scan(n, s.scan);
    if (const YAML::Node n = root["mapping"]) {
      check_map(n, "mapping", {"dense"});
      if (const YAML::Node d = n["dense"]) s.mapping.dense = boolean(d, "dense");
    }
    if (!root["curve"]) fail(root, "missing 'curve'");
    curve(root["curve"], s.curve);
    if (const YAML::Node n = root["force"]) {
      check_map(n, "force", {"start_N", "end_N"});
      positive(n, "start_N", s.force.start_N, true);
      s.force.end_N = s.force.start_N;
      positive(n, "end_N", s.force.end_N, true);
    }
    if (const YAML::Node n = root["timing"]) {
      check_map(n, "timing", {"slide_speed_mps", "max_accel_mps2", "approach_speed_mps", "touch_speed_mps", "force_rise_s"});
      ranged(n, "slide_speed_mps", s.timing.slide_speed_mps, kSlideSpeed);
      ranged(n, "max_accel_mps2", s.timing.max_accel_mps2, kMaxAccel);
      ranged(n, "approach_speed_mps", s.timing.approach_speed_mps, kApproachSpeed);
      ranged(n, "touch_speed_mps", s.timing.touch_speed_mps, kTouchSpeed);
      ranged(n, "force_rise_s", s.timing.force_rise_s, kForceRise);
    }
    named(root, "state_source", s.state_source, autonomy::parse_state_source);
    if (const YAML::Node n = root["noise"]) {
      check_map(n, "noise", {"mocap_position_m", "mocap_attitude_rad", "mocap_latency_s", "wind_gust_N",
                             "imu_accel_bias_mps2", "imu_gyro_bias_radps", "vision_latency_s", "force_sensor_noise_N",
                             "force_sensor_bias_N", "force_sensor_bandwidth_hz"});
      positive(n, "mocap_position_m", s.noise.mocap_position_m, true);
      positive(n, "mocap_attitude_rad", s.noise.mocap_attitude_rad, true);
      positive(n, "mocap_latency_s", s.noise.mocap_latency_s, true);
      positive(n, "wind_gust_N", s.noise.wind_gust_N, true);
      if (s.noise.wind_gust_N > kMaxWindGust_N) {
        fail(n["wind_gust_N"], "'wind_gust_N': expected at most " + shortest(kMaxWindGust_N) + " N");
      }
      positive(n, "imu_accel_bias_mps2", s.noise.imu_accel_bias_mps2, true);
      positive(n, "imu_gyro_bias_radps", s.noise.imu_gyro_bias_radps, true);
      positive(n, "vision_latency_s", s.noise.vision_latency_s, true);
      ranged(n, "force_sensor_noise_N", s.noise.force_sensor_noise_N, kForceSensorNoise);
      ranged(n, "force_sensor_bias_N", s.noise.force_sensor_bias_N, kForceSensorNoise);
      ranged(n, "force_sensor_bandwidth_hz", s.noise.force_sensor_bandwidth_hz, kForceSensorBandwidth);
      if (s.noise.vision_latency_s > kMaxVisionLatency_s) {
        fail(n["vision_latency_s"], "'vision_latency_s': expected at most " + shortest(kMaxVisionLatency_s) + " s");
      }
    }
    if (const YAML::Node n = root["plant"]) plant(n, s.plant);
    // What is derived from several keys, before anything flies (flight_problem, curve_problem),
    // reported at the key it is most about.
    const YAML::Node robot = root["robot"], scan = root["scan"], curve = root["curve"];
    if (const auto problem = plant_problem(s)) {
      const YAML::Node p = root["plant"];
      const std::string key = problem->key.substr(problem->key.find('.') + 1);
      fail(p && p[key] ? p[key] : (p ? p : root), problem->message);
    }
    if (const auto problem = flight_problem(s)) {
      const YAML::Node at = problem->key == "robot.start_position"
                                ? (robot && robot["start_position"] ? robot["start_position"] : root["target"])
                                : (scan && scan["speed_mps"] ? scan["speed_mps"] : root);
      fail(at, problem->message);
    }
    if (const auto problem = curve_problem(s)) {
      const YAML::Node at = problem->key == "curve.spec"
                                ? (curve["spec"] ? curve["spec"] : curve)
                                : (curve["up"] ? curve["up"] : (curve["direction"] ? curve["direction"] : curve));
      fail(at, problem->message);
    }
    return s;
  }
};

}  // namespace


ScenarioFile load_scenario_file(const std::filesystem::path& path, const std::vector<std::string>& overrides) {
  ScenarioParser parser(path);
  YAML::Node root = parser.load();
  for (const std::string& text : overrides) {
    const std::size_t eq = text.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw std::runtime_error("--set '" + text + "': expected dotted.key=value");
    }
    YAML::Node value;
    try {
      value = YAML::Load(text.substr(eq + 1));
    } catch (const YAML::Exception& e) {
      throw std::runtime_error("--set '" + text + "': the value is not valid YAML (" + e.msg + ")");
    }
    io::detail::YamlReader::check_unique_keys(value, [&](const YAML::Mark&, const std::string& what) {
      throw std::runtime_error("--set '" + text + "': " + what);
    });
    // Walk (and create) the maps down to the last key; the checks below then judge it.
    std::vector<std::string> keys;
    std::size_t from = 0;
    const std::string dotted = text.substr(0, eq);
    for (std::size_t dot; (dot = dotted.find('.', from)) != std::string::npos; from = dot + 1) keys.push_back(dotted.substr(from, dot - from));
    keys.push_back(dotted.substr(from));
    if (!root.IsMap()) throw std::runtime_error("--set '" + text + "': the scenario is not a map");
    std::vector<YAML::Node> chain{root};
    for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
      if (keys[i].empty()) throw std::runtime_error("--set '" + text + "': empty key");
      YAML::Node next = chain.back()[keys[i]];
      if (!next.IsDefined() || next.IsNull()) {
        chain.back()[keys[i]] = YAML::Node(YAML::NodeType::Map);
        next = chain.back()[keys[i]];
      }
      if (!next.IsMap()) throw std::runtime_error("--set '" + text + "': '" + keys[i] + "' is not a section");
      chain.push_back(next);
    }
    chain.back()[keys.back()] = value;
    parser.add_origin(value, "--set '" + text + "'");
  }
  ScenarioFile scenario = parser.scenario(root);
  scenario.overrides = overrides;
  root["target"]["mesh"] = std::filesystem::absolute(scenario.target.mesh).lexically_normal().string();
  YAML::Emitter emitter;
  emitter << root;
  scenario.resolved_yaml = std::string(emitter.c_str()) + "\n";
  // Every value was checked where it was read; the same checks by key are a backstop.
  try {
    validate(scenario);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  return scenario;
}

}  // namespace vbic::scenario
