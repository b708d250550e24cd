// mav0/mission.yaml: the mission's parameters, written with yaml-cpp's emitter at 17 significant
// digits and read back with its parser (both round-trip a double exactly).
#include "vbic/recording/mission_file.hpp"

#include <yaml-cpp/yaml.h>

#include <stdexcept>
#include <string>

namespace vbic::recording {
namespace {

void emit_vector(YAML::Emitter& out, const char* key, const Eigen::Vector3d& v) {
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq << v.x() << v.y() << v.z() << YAML::EndSeq;
}

void emit_pose(YAML::Emitter& out, const char* key, const geometry::Posed& X) {
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "rotation" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out << X.linear()(r, c);
  }
  out << YAML::EndSeq;
  emit_vector(out, "translation", X.translation());
  out << YAML::EndMap;
}

template <class T>
void emit(YAML::Emitter& out, const char* key, const T& value) {
  out << YAML::Key << key << YAML::Value << value;
}

// Reading: every key required, its path named in the error.
struct Reader {
  std::string file;

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw std::runtime_error("mission parameters '" + file + "': '" + key + "': " + what);
  }
  YAML::Node at(const YAML::Node& node, const std::string& parent, const char* key) const {
    const YAML::Node child = node[key];
    if (!child) fail(parent.empty() ? key : parent + "." + key, "missing");
    return child;
  }
  template <class T>
  T get(const YAML::Node& node, const std::string& parent, const char* key) const {
    const YAML::Node child = at(node, parent, key);
    try {
      return child.as<T>();
    } catch (const YAML::Exception& e) {
      fail(parent.empty() ? key : parent + "." + key, e.what());
    }
  }
  Eigen::Vector3d vector(const YAML::Node& node, const std::string& parent, const char* key) const {
    const YAML::Node child = at(node, parent, key);
    if (!child.IsSequence() || child.size() != 3) fail(parent + "." + key, "expected 3 numbers");
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = child[i].as<double>();
    return v;
  }
  geometry::Posed pose(const YAML::Node& node, const std::string& parent, const char* key) const {
    const YAML::Node child = at(node, parent, key);
    const YAML::Node R = at(child, parent + "." + key, "rotation");
    if (!R.IsSequence() || R.size() != 9) fail(parent + "." + key + ".rotation", "expected 9 numbers (row-major)");
    geometry::Posed X = geometry::Posed::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) X.linear()(r, c) = R[static_cast<std::size_t>(3 * r + c)].as<double>();
    }
    X.translation() = vector(child, parent + "." + key, "translation");
    return X;
  }
};

}  // namespace

void write_mission_params(std::ostream& stream, const autonomy::MissionParams& p) {
  p.validate();
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::Comment("what the robot was told before the mission (autonomy::MissionParams)");
  out << YAML::BeginMap;
  out << YAML::Key << "vehicle" << YAML::Value << YAML::BeginMap;
  emit(out, "arm_length_m", p.vehicle.arm_length_m);
  emit(out, "tilt_deg", p.vehicle.tilt_deg);
  emit(out, "first_arm_deg", p.vehicle.first_arm_deg);
  emit(out, "mass_kg", p.vehicle.mass_kg);
  emit_vector(out, "inertia_diag_kg_m2", p.vehicle.inertia_diag_kg_m2);
  emit(out, "drag_to_thrust_m", p.vehicle.drag_to_thrust_m);
  emit(out, "thrust_coefficient", p.vehicle.thrust_coefficient);
  emit(out, "max_thrust_N", p.vehicle.max_thrust_N);
  emit(out, "motor_time_constant_s", p.vehicle.motor_time_constant_s);
  emit(out, "tool_length_m", p.vehicle.tool_length_m);
  emit(out, "tool_tip_radius_m", p.vehicle.tool_tip_radius_m);
  out << YAML::EndMap;
  emit(out, "gravity_mps2", p.gravity_mps2);
  emit_pose(out, "X_WB_start", p.X_WB_start);
  emit(out, "control_rate_hz", p.control_rate_hz);
  out << YAML::Key << "gains" << YAML::Value << YAML::BeginMap;
  emit(out, "translational_N_per_m", p.gains.translational_N_per_m);
  emit(out, "rotational_N_m_per_rad", p.gains.rotational_N_m_per_rad);
  emit(out, "damping_ratio", p.gains.damping_ratio);
  emit(out, "normal_N_per_m", p.gains.normal_N_per_m);
  emit(out, "tangential_N_per_m", p.gains.tangential_N_per_m);
  emit(out, "interaction_damping_ratio", p.gains.interaction_damping_ratio);
  out << YAML::EndMap;
  out << YAML::Key << "tank" << YAML::Value << YAML::BeginMap;
  emit(out, "initial_J", p.tank.initial_J);
  emit(out, "min_J", p.tank.min_J);
  emit(out, "max_J", p.tank.max_J);
  out << YAML::EndMap;
  out << YAML::Key << "force_feedback" << YAML::Value << YAML::BeginMap;
  emit(out, "enabled", p.force_feedback.enabled);
  emit(out, "bandwidth_hz", p.force_feedback.bandwidth_hz);
  emit(out, "max_correction_N", p.force_feedback.max_correction_N);
  emit(out, "release_time_s", p.force_feedback.release_time_s);
  out << YAML::EndMap;
  emit(out, "force_sensor_noise_N", p.force_sensor_noise_N);
  out << YAML::Key << "state_noise" << YAML::Value << YAML::BeginMap;
  emit(out, "position_m", p.state_noise.position_m);
  emit(out, "attitude_rad", p.state_noise.attitude_rad);
  emit(out, "linear_velocity_mps", p.state_noise.linear_velocity_mps);
  emit(out, "angular_velocity_radps", p.state_noise.angular_velocity_radps);
  out << YAML::EndMap;
  const geometry::PinholeIntrinsics& K = p.camera.calibration.intrinsics;
  out << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
  emit(out, "width", K.width);
  emit(out, "height", K.height);
  emit(out, "fx", K.fx);
  emit(out, "fy", K.fy);
  emit(out, "cx", K.cx);
  emit(out, "cy", K.cy);
  emit(out, "baseline_m", p.camera.calibration.baseline_m);
  emit(out, "stereo", p.camera.stereo);
  emit_pose(out, "X_BC", p.camera.X_BC);
  emit(out, "rate_hz", p.camera.rate_hz);
  out << YAML::EndMap;
  emit(out, "dense_cloud", p.dense_cloud);
  emit_vector(out, "box_centre_W", p.box_centre_W);
  emit_vector(out, "box_size", p.box_size);
  out << YAML::Key << "scan" << YAML::Value << YAML::BeginMap;
  emit(out, "standoff_m", p.scan.standoff_m);
  emit(out, "arc_deg", p.scan.arc_deg);
  emit(out, "passes", p.scan.passes);
  emit(out, "speed_mps", p.scan.speed_mps);
  emit(out, "angular_speed_radps", p.scan.angular_speed_radps);
  emit(out, "min_height_m", p.scan.min_height_m);
  emit(out, "waypoint_spacing_deg", p.scan.waypoint_spacing_deg);
  out << YAML::EndMap;
  const autonomy::MissionCurve& c = p.curve;
  out << YAML::Key << "curve" << YAML::Value << YAML::BeginMap;
  emit(out, "kind", c.spec.kind);
  out << YAML::Key << "params" << YAML::Value << YAML::Flow << YAML::BeginMap;
  for (const auto& [key, value] : c.spec.params) emit(out, key.c_str(), value);
  out << YAML::EndMap;
  emit(out, "path", c.spec.path);
  out << YAML::Key << "polyline" << YAML::Value << YAML::BeginSeq;
  for (const Eigen::Vector2d& q : c.polyline) out << YAML::Flow << YAML::BeginSeq << q.x() << q.y() << YAML::EndSeq;
  out << YAML::EndSeq;
  emit_vector(out, "origin_W", c.origin_W);
  emit_vector(out, "direction_W", c.direction_W);
  if (c.up_W) emit_vector(out, "up_W", *c.up_W);
  emit(out, "samples", c.samples);
  emit(out, "method", std::string(planning::to_string(c.method)));
  emit(out, "smoothing_m", c.smoothing_m);
  emit(out, "bridge_gaps_m", c.bridge_gaps_m);
  emit(out, "roll_deg", c.roll_deg);
  emit(out, "roll_free", c.roll_free);
  emit(out, "max_tilt_deg", c.max_tilt_deg);
  out << YAML::EndMap;
  emit(out, "force_start_N", p.force_start_N);
  emit(out, "force_end_N", p.force_end_N);
  out << YAML::Key << "timing" << YAML::Value << YAML::BeginMap;
  emit(out, "slide_speed_mps", p.timing.slide_speed_mps);
  emit(out, "max_accel_mps2", p.timing.max_accel_mps2);
  emit(out, "approach_speed_mps", p.timing.approach_speed_mps);
  emit(out, "touch_speed_mps", p.timing.touch_speed_mps);
  emit(out, "force_rise_s", p.timing.force_rise_s);
  out << YAML::EndMap;
  emit(out, "friction", p.friction);
  emit(out, "wind_gust_N", p.wind_gust_N);
  emit(out, "state_source", std::string(autonomy::to_string(p.state_source)));
  emit(out, "vision_latency_s", p.vision_latency_s);
  out << YAML::EndMap;
  stream << out.c_str() << '\n';
}

autonomy::MissionParams read_mission_params(const std::filesystem::path& path) {
  const Reader r{path.string()};
  YAML::Node root;
  try {
    root = YAML::LoadFile(path.string());
  } catch (const YAML::Exception& e) {
    throw std::runtime_error("mission parameters '" + path.string() + "': " + e.what());
  }
  if (!root.IsMap()) throw std::runtime_error("mission parameters '" + path.string() + "': expected a YAML map");
  autonomy::MissionParams p;
  const YAML::Node v = r.at(root, "", "vehicle");
  p.vehicle.arm_length_m = r.get<double>(v, "vehicle", "arm_length_m");
  p.vehicle.tilt_deg = r.get<double>(v, "vehicle", "tilt_deg");
  p.vehicle.first_arm_deg = r.get<double>(v, "vehicle", "first_arm_deg");
  p.vehicle.mass_kg = r.get<double>(v, "vehicle", "mass_kg");
  p.vehicle.inertia_diag_kg_m2 = r.vector(v, "vehicle", "inertia_diag_kg_m2");
  p.vehicle.drag_to_thrust_m = r.get<double>(v, "vehicle", "drag_to_thrust_m");
  p.vehicle.thrust_coefficient = r.get<double>(v, "vehicle", "thrust_coefficient");
  p.vehicle.max_thrust_N = r.get<double>(v, "vehicle", "max_thrust_N");
  p.vehicle.motor_time_constant_s = r.get<double>(v, "vehicle", "motor_time_constant_s");
  p.vehicle.tool_length_m = r.get<double>(v, "vehicle", "tool_length_m");
  p.vehicle.tool_tip_radius_m = r.get<double>(v, "vehicle", "tool_tip_radius_m");
  p.gravity_mps2 = r.get<double>(root, "", "gravity_mps2");
  p.X_WB_start = r.pose(root, "", "X_WB_start");
  p.control_rate_hz = r.get<double>(root, "", "control_rate_hz");
  const YAML::Node g = r.at(root, "", "gains");
  p.gains.translational_N_per_m = r.get<double>(g, "gains", "translational_N_per_m");
  p.gains.rotational_N_m_per_rad = r.get<double>(g, "gains", "rotational_N_m_per_rad");
  p.gains.damping_ratio = r.get<double>(g, "gains", "damping_ratio");
  p.gains.normal_N_per_m = r.get<double>(g, "gains", "normal_N_per_m");
  p.gains.tangential_N_per_m = r.get<double>(g, "gains", "tangential_N_per_m");
  p.gains.interaction_damping_ratio = r.get<double>(g, "gains", "interaction_damping_ratio");
  const YAML::Node t = r.at(root, "", "tank");
  p.tank.initial_J = r.get<double>(t, "tank", "initial_J");
  p.tank.min_J = r.get<double>(t, "tank", "min_J");
  p.tank.max_J = r.get<double>(t, "tank", "max_J");
  const YAML::Node ff = r.at(root, "", "force_feedback");
  p.force_feedback.enabled = r.get<bool>(ff, "force_feedback", "enabled");
  p.force_feedback.bandwidth_hz = r.get<double>(ff, "force_feedback", "bandwidth_hz");
  p.force_feedback.max_correction_N = r.get<double>(ff, "force_feedback", "max_correction_N");
  p.force_feedback.release_time_s = r.get<double>(ff, "force_feedback", "release_time_s");
  p.force_sensor_noise_N = r.get<double>(root, "", "force_sensor_noise_N");
  const YAML::Node sn = r.at(root, "", "state_noise");
  p.state_noise.position_m = r.get<double>(sn, "state_noise", "position_m");
  p.state_noise.attitude_rad = r.get<double>(sn, "state_noise", "attitude_rad");
  p.state_noise.linear_velocity_mps = r.get<double>(sn, "state_noise", "linear_velocity_mps");
  p.state_noise.angular_velocity_radps = r.get<double>(sn, "state_noise", "angular_velocity_radps");
  const YAML::Node cam = r.at(root, "", "camera");
  geometry::PinholeIntrinsics& K = p.camera.calibration.intrinsics;
  K.width = r.get<int>(cam, "camera", "width");
  K.height = r.get<int>(cam, "camera", "height");
  K.fx = r.get<double>(cam, "camera", "fx");
  K.fy = r.get<double>(cam, "camera", "fy");
  K.cx = r.get<double>(cam, "camera", "cx");
  K.cy = r.get<double>(cam, "camera", "cy");
  p.camera.calibration.baseline_m = r.get<double>(cam, "camera", "baseline_m");
  p.camera.stereo = r.get<bool>(cam, "camera", "stereo");
  p.camera.X_BC = r.pose(cam, "camera", "X_BC");
  p.camera.rate_hz = r.get<double>(cam, "camera", "rate_hz");
  p.dense_cloud = r.get<bool>(root, "", "dense_cloud");
  p.box_centre_W = r.vector(root, "", "box_centre_W");
  p.box_size = r.vector(root, "", "box_size");
  const YAML::Node s = r.at(root, "", "scan");
  p.scan.standoff_m = r.get<double>(s, "scan", "standoff_m");
  p.scan.arc_deg = r.get<double>(s, "scan", "arc_deg");
  p.scan.passes = r.get<int>(s, "scan", "passes");
  p.scan.speed_mps = r.get<double>(s, "scan", "speed_mps");
  p.scan.angular_speed_radps = r.get<double>(s, "scan", "angular_speed_radps");
  p.scan.min_height_m = r.get<double>(s, "scan", "min_height_m");
  p.scan.waypoint_spacing_deg = r.get<double>(s, "scan", "waypoint_spacing_deg");
  const YAML::Node c = r.at(root, "", "curve");
  autonomy::MissionCurve& curve = p.curve;
  curve.spec.kind = r.get<std::string>(c, "curve", "kind");
  const YAML::Node params = r.at(c, "curve", "params");
  if (!params.IsMap()) r.fail("curve.params", "expected a map of numbers");
  for (const auto& entry : params) curve.spec.params[entry.first.as<std::string>()] = entry.second.as<double>();
  curve.spec.path = r.get<std::string>(c, "curve", "path");
  const YAML::Node polyline = r.at(c, "curve", "polyline");
  if (!polyline.IsSequence()) r.fail("curve.polyline", "expected a list of [x, y]");
  for (const YAML::Node& q : polyline) {
    if (!q.IsSequence() || q.size() != 2) r.fail("curve.polyline", "expected [x, y] points");
    curve.polyline.emplace_back(q[0].as<double>(), q[1].as<double>());
  }
  curve.origin_W = r.vector(c, "curve", "origin_W");
  curve.direction_W = r.vector(c, "curve", "direction_W");
  if (c["up_W"]) curve.up_W = r.vector(c, "curve", "up_W");
  curve.samples = r.get<int>(c, "curve", "samples");
  try {
    curve.method = planning::parse_projection_method(r.get<std::string>(c, "curve", "method"));
  } catch (const std::invalid_argument& e) {
    r.fail("curve.method", e.what());
  }
  curve.smoothing_m = r.get<double>(c, "curve", "smoothing_m");
  curve.bridge_gaps_m = r.get<double>(c, "curve", "bridge_gaps_m");
  curve.roll_deg = r.get<double>(c, "curve", "roll_deg");
  curve.roll_free = r.get<bool>(c, "curve", "roll_free");
  curve.max_tilt_deg = r.get<double>(c, "curve", "max_tilt_deg");
  p.force_start_N = r.get<double>(root, "", "force_start_N");
  p.force_end_N = r.get<double>(root, "", "force_end_N");
  const YAML::Node tm = r.at(root, "", "timing");
  p.timing.slide_speed_mps = r.get<double>(tm, "timing", "slide_speed_mps");
  p.timing.max_accel_mps2 = r.get<double>(tm, "timing", "max_accel_mps2");
  p.timing.approach_speed_mps = r.get<double>(tm, "timing", "approach_speed_mps");
  p.timing.touch_speed_mps = r.get<double>(tm, "timing", "touch_speed_mps");
  p.timing.force_rise_s = r.get<double>(tm, "timing", "force_rise_s");
  p.friction = r.get<double>(root, "", "friction");
  p.wind_gust_N = r.get<double>(root, "", "wind_gust_N");
  const std::string source = r.get<std::string>(root, "", "state_source");
  if (source == "mocap") p.state_source = autonomy::StateSource::motion_capture;
  else if (source == "visual") p.state_source = autonomy::StateSource::visual;
  else r.fail("state_source", "expected 'mocap' or 'visual', got '" + source + "'");
  p.vision_latency_s = r.get<double>(root, "", "vision_latency_s");
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("mission parameters '" + path.string() + "': " + e.what());
  }
  return p;
}

}  // namespace vbic::recording
