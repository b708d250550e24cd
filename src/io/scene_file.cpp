// Scene files through yaml-cpp (src/io/yaml_reader.hpp checks every value and names its line).
#include "vbic/io/scene_file.hpp"

#include "yaml_reader.hpp"

#include "vbic/geometry/point_cloud.hpp"

#include <cmath>

namespace vbic::io {
namespace {

class SceneParser : public detail::YamlReader {
 public:
  explicit SceneParser(std::filesystem::path path) : YamlReader("scene", std::move(path)) {}

  SceneTarget target(const YAML::Node& node) const {
    check_map(node, "target", {"name", "mesh", "pose"});
    const YAML::Node mesh = node["mesh"];
    if (!mesh) fail(node, "target: missing 'mesh'");
    SceneTarget t;
    t.mesh = existing_file(mesh, "mesh");
    t.name = t.mesh.stem().string();
    if (const YAML::Node name = node["name"]) {
      if (!name.IsScalar()) fail(name, "'name': expected a string");
      t.name = name.Scalar();
    }
    if (const YAML::Node p = node["pose"]) {
      t.X_WT = pose(p);
      // What the renderer and the simulator take (geometry::kMaxCoordinate_m), said at its line.
      if (t.X_WT.translation().cwiseAbs().maxCoeff() > geometry::kMaxCoordinate_m) {
        fail(p["position"] ? p["position"] : p, "'position': expected coordinates within ±1e6 m");
      }
    }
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
        if (direction.norm() < 1e-9 || !std::isfinite(direction.norm())) {
          fail(d, "'direction': expected a non-zero vector of finite length");
        }
        s.light.direction_W = direction.normalized();
      }
    }
    return s;
  }
};

}  // namespace

SceneDescription load_scene_file(const std::filesystem::path& path) {
  const SceneParser parser(path);
  return parser.scene(parser.load());
}

}  // namespace vbic::io
