#pragma once
/// \file
/// Scene files (YAML, docs/scene.md): which target meshes stand where in the world W, the
/// background colour and the light. The simulator and the renderer build their worlds from it.

#include "vbic/geometry/se3.hpp"

#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <vector>

namespace vbic::io {

/// One rigid target: a mesh (in its own frame T, metres) placed at X_WT.
struct SceneTarget {
  std::string name;                                    ///< `name:`, else the mesh file's stem
  std::filesystem::path mesh;                          ///< resolved against the scene file's folder
  geometry::Posed X_WT = geometry::Posed::Identity();  ///< pose of target T in world W
};

/// A directional light plus an ambient term: colour = albedo · (ambient + diffuse · max(0, −n·d)).
struct SceneLight {
  double ambient = 0.35;  ///< [0, 1]
  double diffuse = 0.65;  ///< [0, 1]
  /// Unit direction the light travels, in W (from the light towards the scene): by default
  /// from above and behind a camera at the origin looking along +x.
  Eigen::Vector3d direction_W = Eigen::Vector3d(0.5, 0.2, -1.0).normalized();
};

struct SceneDescription {
  std::vector<SceneTarget> targets;
  Eigen::Vector3f background_rgb = Eigen::Vector3f(0.55f, 0.62f, 0.70f);  ///< [0, 1]
  SceneLight light;
};

/// Parses a scene file. Mesh paths are resolved against the file's folder (absolute paths kept)
/// and must exist; the meshes themselves are not loaded. Throws std::runtime_error naming the
/// file and the line (and the key) for a syntax error, an unknown key, a value of the wrong type
/// or size, a position beyond ±1e6 m, a light direction of zero or overflowing length, a
/// non-unit quaternion (|‖q‖ − 1| > 1e-3; close ones are normalised), both
/// `orientation_wxyz` and `rpy_deg` in one pose, a missing `mesh`, or a mesh file that does not exist.
[[nodiscard]] SceneDescription load_scene_file(const std::filesystem::path& path);

}  // namespace vbic::io
