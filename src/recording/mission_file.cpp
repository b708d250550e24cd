// mav0/mission.yaml: the mission's parameters, written with yaml-cpp's emitter at 17 significant
// digits and read back with its parser (both round-trip a double exactly). One list of the
// fields (fields() below) serves the writer and the reader, so that they cannot drift apart.
#include "vbic/recording/mission_file.hpp"

#include <yaml-cpp/yaml.h>

#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace vbic::recording {
namespace {

// Every field of MissionParams, in file order, for an archive `a` that writes or reads them.
template <class Params, class Archive>
void fields(Params& p, Archive& a) {
  a.section("vehicle", [&] {
    a("arm_length_m", p.vehicle.arm_length_m);
    a("tilt_deg", p.vehicle.tilt_deg);
    a("first_arm_deg", p.vehicle.first_arm_deg);
    a("mass_kg", p.vehicle.mass_kg);
    a("inertia_diag_kg_m2", p.vehicle.inertia_diag_kg_m2);
    a("drag_to_thrust_m", p.vehicle.drag_to_thrust_m);
    a("thrust_coefficient", p.vehicle.thrust_coefficient);
    a("max_thrust_N", p.vehicle.max_thrust_N);
    a("motor_time_constant_s", p.vehicle.motor_time_constant_s);
    a("tool_length_m", p.vehicle.tool_length_m);
    a("tool_tip_radius_m", p.vehicle.tool_tip_radius_m);
  });
  a("gravity_mps2", p.gravity_mps2);
  a("X_WB_start", p.X_WB_start);
  a("control_rate_hz", p.control_rate_hz);
  a.section("gains", [&] {
    a("translational_N_per_m", p.gains.translational_N_per_m);
    a("rotational_N_m_per_rad", p.gains.rotational_N_m_per_rad);
    a("damping_ratio", p.gains.damping_ratio);
    a("normal_N_per_m", p.gains.normal_N_per_m);
    a("tangential_N_per_m", p.gains.tangential_N_per_m);
    a("interaction_damping_ratio", p.gains.interaction_damping_ratio);
  });
  a.section("tank", [&] {
    a("initial_J", p.tank.initial_J);
    a("min_J", p.tank.min_J);
    a("max_J", p.tank.max_J);
  });
  a.section("force_feedback", [&] {
    a("enabled", p.force_feedback.enabled);
    a("bandwidth_hz", p.force_feedback.bandwidth_hz);
    a("max_correction_N", p.force_feedback.max_correction_N);
    a("release_time_s", p.force_feedback.release_time_s);
  });
  a("force_sensor_noise_N", p.force_sensor_noise_N);
  a.section("state_noise", [&] {
    a("position_m", p.state_noise.position_m);
    a("attitude_rad", p.state_noise.attitude_rad);
    a("linear_velocity_mps", p.state_noise.linear_velocity_mps);
    a("angular_velocity_radps", p.state_noise.angular_velocity_radps);
  });
  a.section("camera", [&] {
    a("width", p.camera.calibration.intrinsics.width);
    a("height", p.camera.calibration.intrinsics.height);
    a("fx", p.camera.calibration.intrinsics.fx);
    a("fy", p.camera.calibration.intrinsics.fy);
    a("cx", p.camera.calibration.intrinsics.cx);
    a("cy", p.camera.calibration.intrinsics.cy);
    a("baseline_m", p.camera.calibration.baseline_m);
    a("stereo", p.camera.stereo);
    a("X_BC", p.camera.X_BC);
    a("rate_hz", p.camera.rate_hz);
  });
  a("dense_cloud", p.dense_cloud);
  a("box_centre_W", p.box_centre_W);
  a("box_size", p.box_size);
  a.section("scan", [&] {
    a("standoff_m", p.scan.standoff_m);
    a("arc_deg", p.scan.arc_deg);
    a("passes", p.scan.passes);
    a("speed_mps", p.scan.speed_mps);
    a("angular_speed_radps", p.scan.angular_speed_radps);
    a("min_height_m", p.scan.min_height_m);
    a("waypoint_spacing_deg", p.scan.waypoint_spacing_deg);
  });
  a.section("curve", [&] {
    a("kind", p.curve.spec.kind);
    a("params", p.curve.spec.params);
    a("path", p.curve.spec.path);
    a("polyline", p.curve.polyline);
    a("origin_W", p.curve.origin_W);
    a("direction_W", p.curve.direction_W);
    a("up_W", p.curve.up_W);
    a("samples", p.curve.samples);
    a("method", p.curve.method);
    a("smoothing_m", p.curve.smoothing_m);
    a("bridge_gaps_m", p.curve.bridge_gaps_m);
    a("roll_deg", p.curve.roll_deg);
    a("roll_free", p.curve.roll_free);
    a("max_tilt_deg", p.curve.max_tilt_deg);
    a("max_normal_sigma_deg", p.curve.max_normal_sigma_deg);
  });
  a("force_start_N", p.force_start_N);
  a("force_end_N", p.force_end_N);
  a.section("timing", [&] {
    a("slide_speed_mps", p.timing.slide_speed_mps);
    a("max_accel_mps2", p.timing.max_accel_mps2);
    a("approach_speed_mps", p.timing.approach_speed_mps);
    a("touch_speed_mps", p.timing.touch_speed_mps);
    a("force_rise_s", p.timing.force_rise_s);
  });
  a("friction", p.friction);
  a("wind_gust_N", p.wind_gust_N);
  a("state_source", p.state_source);
  a("vision_latency_s", p.vision_latency_s);
}

class Writer {
 public:
  explicit Writer(YAML::Emitter& out) : out_(out) {}
  void section(const char* key, const std::function<void()>& body) {
    out_ << YAML::Key << key << YAML::Value << YAML::BeginMap;
    body();
    out_ << YAML::EndMap;
  }
  template <class T>
  void operator()(const char* key, const T& value) {
    out_ << YAML::Key << key << YAML::Value << value;
  }
  void operator()(const char* key, const Eigen::Vector3d& v) {
    out_ << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq << v.x() << v.y() << v.z() << YAML::EndSeq;
  }
  void operator()(const char* key, const geometry::Posed& X) {
    section(key, [&] {
      out_ << YAML::Key << "rotation" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) out_ << X.linear()(r, c);
      }
      out_ << YAML::EndSeq;
      (*this)("translation", Eigen::Vector3d(X.translation()));
    });
  }
  void operator()(const char* key, const std::optional<Eigen::Vector3d>& v) {
    if (v) (*this)(key, *v);
  }
  void operator()(const char* key, const std::map<std::string, double>& values) {
    out_ << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginMap;
    for (const auto& [name, value] : values) out_ << YAML::Key << name << YAML::Value << value;
    out_ << YAML::EndMap;
  }
  void operator()(const char* key, const std::vector<Eigen::Vector2d>& points) {
    out_ << YAML::Key << key << YAML::Value << YAML::BeginSeq;
    for (const Eigen::Vector2d& q : points) out_ << YAML::Flow << YAML::BeginSeq << q.x() << q.y() << YAML::EndSeq;
    out_ << YAML::EndSeq;
  }
  void operator()(const char* key, planning::ProjectionMethod method) { (*this)(key, std::string(planning::to_string(method))); }
  void operator()(const char* key, autonomy::StateSource source) { (*this)(key, std::string(autonomy::to_string(source))); }

 private:
  YAML::Emitter& out_;
};

// Every key required; an error names the file and the dotted key.
class Reader {
 public:
  Reader(std::string file, YAML::Node root) : file_(std::move(file)), nodes_{std::move(root)} {}

  void section(const char* key, const std::function<void()>& body) {
    const YAML::Node node = child(key);
    if (!node.IsMap()) fail(key, "expected a map");
    nodes_.push_back(node);
    path_.push_back(key);
    body();
    path_.pop_back();
    nodes_.pop_back();
  }
  template <class T>
  void operator()(const char* key, T& value) {
    const YAML::Node node = child(key);
    try {
      value = node.as<T>();
    } catch (const YAML::Exception& e) {
      fail(key, e.what());
    }
  }
  void operator()(const char* key, Eigen::Vector3d& v) {
    const std::vector<double> values = numbers(key, child(key), 3);
    v = Eigen::Vector3d(values[0], values[1], values[2]);
  }
  void operator()(const char* key, geometry::Posed& X) {
    X = geometry::Posed::Identity();
    section(key, [&] {
      const std::vector<double> R = numbers("rotation", child("rotation"), 9);
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) X.linear()(r, c) = R[static_cast<std::size_t>(3 * r + c)];
      }
      Eigen::Vector3d t;
      (*this)("translation", t);
      X.translation() = t;
    });
  }
  void operator()(const char* key, std::optional<Eigen::Vector3d>& v) {
    v.reset();
    if (!nodes_.back()[key]) return;  // the one optional key
    Eigen::Vector3d value;
    (*this)(key, value);
    v = value;
  }
  void operator()(const char* key, std::map<std::string, double>& values) {
    const YAML::Node node = child(key);
    if (!node.IsMap()) fail(key, "expected a map of numbers");
    values.clear();
    for (const auto& entry : node) {
      const std::string name = entry.first.as<std::string>();
      values[name] = numbers(name.c_str(), entry.second, 1)[0];
    }
  }
  void operator()(const char* key, std::vector<Eigen::Vector2d>& points) {
    const YAML::Node node = child(key);
    if (!node.IsSequence()) fail(key, "expected a list of [x, y]");
    points.clear();
    for (const YAML::Node& q : node) {
      const std::vector<double> xy = numbers(key, q, 2);
      points.emplace_back(xy[0], xy[1]);
    }
  }
  void operator()(const char* key, planning::ProjectionMethod& method) {
    std::string text;
    (*this)(key, text);
    try {
      method = planning::parse_projection_method(text);
    } catch (const std::invalid_argument& e) {
      fail(key, e.what());
    }
  }
  void operator()(const char* key, autonomy::StateSource& source) {
    std::string text;
    (*this)(key, text);
    try {
      source = autonomy::parse_state_source(text);
    } catch (const std::invalid_argument& e) {
      fail(key, e.what());
    }
  }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    std::string dotted;
    for (const std::string& part : path_) dotted += part + ".";
    throw std::runtime_error("mission parameters '" + file_ + "': '" + dotted + key + "': " + what);
  }

 private:
  YAML::Node child(const char* key) const {
    const YAML::Node node = nodes_.back()[key];
    if (!node) fail(key, "missing");
    return node;
  }
  std::vector<double> numbers(const char* key, const YAML::Node& node, std::size_t count) const {
    std::vector<double> out;
    try {
      if (count == 1 && node.IsScalar()) return {node.as<double>()};
      if (!node.IsSequence() || node.size() != count) fail(key, "expected " + std::to_string(count) + " numbers");
      for (const YAML::Node& n : node) out.push_back(n.as<double>());
    } catch (const YAML::Exception& e) {
      fail(key, e.what());
    }
    return out;
  }

  std::string file_;
  std::vector<YAML::Node> nodes_;
  std::vector<std::string> path_;
};

}  // namespace

void write_mission_params(std::ostream& stream, const autonomy::MissionParams& p) {
  p.validate();
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::Comment("what the robot was told before the mission (autonomy::MissionParams)");
  out << YAML::BeginMap;
  Writer writer(out);
  fields(p, writer);
  out << YAML::EndMap;
  stream << out.c_str() << '\n';
}

autonomy::MissionParams read_mission_params(const std::filesystem::path& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path.string());
  } catch (const YAML::Exception& e) {
    throw std::runtime_error("mission parameters '" + path.string() + "': " + e.what());
  }
  if (!root.IsMap()) throw std::runtime_error("mission parameters '" + path.string() + "': expected a YAML map");
  autonomy::MissionParams p;
  Reader reader(path.string(), root);
  fields(p, reader);
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("mission parameters '" + path.string() + "': " + e.what());
  }
  return p;
}

}  // namespace vbic::recording
