// Scene files through yaml-cpp. Every value is checked against what the key expects, and every
// error carries the line (yaml-cpp's Mark) so that a typo in a scene is found without guessing.
#include "vbic/io/scene_file.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>

#include <cmath>
#include <initializer_list>
#include <stdexcept>
#include <string>

namespace vbic::io {
namespace {

constexpr double kPi = 3.14159265358979323846;

class Parser {
 public:
  explicit Parser(std::filesystem::path path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& what) const { fail(at.Mark(), what); }
  [[noreturn]] void fail(const YAML::Mark& mark, const std::string& what) const {
    std::string where = "scene '" + path_.string() + "'";
    if (mark.line >= 0) where += " line " + std::to_string(mark.line + 1);
    throw std::runtime_error(where + ": " + what);
  }

  /// `node` must be a map whose keys are all in `allowed`.
  void check_map(const YAML::Node& node, const std::string& what, std::initializer_list<const char*> allowed) const {
    if (!node.IsMap()) fail(node, what + ": expected a map");
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string key = it->first.Scalar();
      bool known = false;
      std::string list;
      for (const char* a : allowed) {
        known = known || key == a;
        list += list.empty() ? a : std::string(", ") + a;
      }
      if (!known) fail(it->first, "unknown key '" + key + "' in " + what + " (expected one of: " + list + ")");
    }
  }

  double number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(node, "'" + key + "': expected a number");
    double value = 0;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(node, "'" + key + "': expected a number, got '" + node.Scalar() + "'");
    }
    if (!std::isfinite(value)) fail(node, "'" + key + "': expected a finite number, got '" + node.Scalar() + "'");
    return value;
  }

  double fraction(const YAML::Node& node, const std::string& key) const {
    const double value = number(node, key);
    if (value < 0 || value > 1) fail(node, "'" + key + "': expected a value in [0, 1], got " + node.Scalar());
    return value;
  }

  template <int N>
  Eigen::Matrix<double, N, 1> vector(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence() || node.size() != N) {
      fail(node, "'" + key + "': expected a list of " + std::to_string(N) + " numbers");
    }
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = number(node[i], key);
    return v;
  }

  geometry::Posed pose(const YAML::Node& node) const {
    check_map(node, "pose", {"position", "orientation_wxyz", "rpy_deg"});
    geometry::Posed X = geometry::Posed::Identity();
    if (node["position"]) X.translation() = vector<3>(node["position"], "position");
    if (node["orientation_wxyz"] && node["rpy_deg"]) {
      fail(node["rpy_deg"], "pose: give either 'orientation_wxyz' or 'rpy_deg', not both");
    }
    if (const YAML::Node q_node = node["orientation_wxyz"]) {
      const Eigen::Vector4d wxyz = vector<4>(q_node, "orientation_wxyz");
      if (std::abs(wxyz.norm() - 1) > 1e-3) {
        fail(q_node, "'orientation_wxyz': expected a unit quaternion, got norm " + std::to_string(wxyz.norm()));
      }
      X.linear() = Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]).normalized().toRotationMatrix();
    }
    if (const YAML::Node rpy_node = node["rpy_deg"]) {
      // Fixed axes x, y, z (REP-103): R = Rz(yaw) Ry(pitch) Rx(roll).
      const Eigen::Vector3d rpy = vector<3>(rpy_node, "rpy_deg") * (kPi / 180);
      X.linear() = (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                    Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                       .toRotationMatrix();
    }
    return X;
  }

  SceneTarget target(const YAML::Node& node) const {
    check_map(node, "target", {"name", "mesh", "pose"});
    const YAML::Node mesh = node["mesh"];
    if (!mesh) fail(node, "target: missing 'mesh'");
    if (!mesh.IsScalar() || mesh.Scalar().empty()) fail(mesh, "'mesh': expected a file path");
    SceneTarget t;
    t.mesh = std::filesystem::path(mesh.Scalar());
    if (t.mesh.is_relative()) t.mesh = path_.parent_path() / t.mesh;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(t.mesh, ec)) fail(mesh, "mesh file '" + t.mesh.string() + "' not found");
    t.name = t.mesh.stem().string();
    if (const YAML::Node name = node["name"]) {
      if (!name.IsScalar()) fail(name, "'name': expected a string");
      t.name = name.Scalar();
    }
    if (const YAML::Node p = node["pose"]) t.X_WT = pose(p);
    return t;
  }

  SceneDescription scene(const YAML::Node& root) const {
    if (!root.IsMap()) fail(root, "expected a map with 'targets' at the top level");
    check_map(root, "the scene", {"description", "targets", "background_rgb", "light"});
    SceneDescription s;
    const YAML::Node targets = root["targets"];
    if (!targets) fail(root, "missing 'targets'");
    if (!targets.IsSequence()) fail(targets, "'targets': expected a list");
    for (const YAML::Node& t : targets) s.targets.push_back(target(t));
    if (const YAML::Node bg = root["background_rgb"]) {
      const Eigen::Vector3d rgb = vector<3>(bg, "background_rgb");
      if (rgb.minCoeff() < 0 || rgb.maxCoeff() > 1) fail(bg, "'background_rgb': expected values in [0, 1]");
      s.background_rgb = rgb.cast<float>();
    }
    if (const YAML::Node light = root["light"]) {
      check_map(light, "light", {"ambient", "diffuse", "direction"});
      if (light["ambient"]) s.light.ambient = fraction(light["ambient"], "ambient");
      if (light["diffuse"]) s.light.diffuse = fraction(light["diffuse"], "diffuse");
      if (const YAML::Node d = light["direction"]) {
        const Eigen::Vector3d direction = vector<3>(d, "direction");
        if (direction.norm() < 1e-9) fail(d, "'direction': expected a non-zero vector");
        s.light.direction_W = direction.normalized();
      }
    }
    return s;
  }

 private:
  std::filesystem::path path_;
};

}  // namespace

SceneDescription load_scene_file(const std::filesystem::path& path) {
  const Parser parser(path);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) parser.fail(YAML::Mark::null_mark(), "no such file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path.string());
  } catch (const YAML::ParserException& e) {
    parser.fail(e.mark, "YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    parser.fail(e.mark, e.msg);
  }
  return parser.scene(root);
}

}  // namespace vbic::io
