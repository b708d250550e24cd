#pragma once
/// \file
/// A textured triangle mesh, the simulator's targets and the ground truth the metrics compare
/// against. Positions in metres in the mesh's own frame; one diffuse texture per mesh.

#include "vbic/io/image.hpp"

#include <Eigen/Core>

#include <filesystem>
#include <vector>

namespace vbic::io {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> positions;  ///< metres
  std::vector<Eigen::Vector3f> normals;    ///< per vertex, unit; empty when the file had none
  std::vector<Eigen::Vector2f> uvs;        ///< per vertex texture coordinates (u right, v up, as OBJ/OpenGL); may be empty
  std::vector<Eigen::Vector3i> triangles;  ///< vertex indices, counter-clockwise seen from outside
  RgbImage texture;                        ///< empty: the mesh is drawn in `diffuse_rgb`
  Eigen::Vector3f diffuse_rgb = Eigen::Vector3f::Constant(0.8f);  ///< [0, 1]

  /// Throws std::invalid_argument naming the first problem: an index out of range, positions that
  /// are not finite or beyond ±1e6 m (geometry::kMaxCoordinate_m), non-finite normals or uvs or
  /// ones whose count differs from the positions', a texture whose bytes do not match its size,
  /// a diffuse colour outside [0, 1], or a degenerate mesh.
  void validate() const;
};

/// Loads a mesh with assimp (OBJ with MTL and texture images, PLY, STL, glTF/GLB, ...). All
/// sub-meshes are merged into one; the first diffuse texture found is used (relative paths are
/// resolved against the mesh file's folder). Missing normals are computed (smooth). The faces
/// are then oriented consistently (io/mesh_orientation.hpp: closed parts outwards, open ones
/// towards their vertex normals), with a note on std::clog naming the file when that changed any.
/// Throws std::runtime_error naming the file and the reason when it cannot be loaded (assimp's)
/// or cannot be oriented consistently (a Möbius-like part, an edge of three or more triangles).
[[nodiscard]] TriangleMesh load_mesh(const std::filesystem::path& path);

/// Writes `mesh` as Wavefront OBJ with an MTL file and, when it has a texture, a PNG next to
/// it (`<stem>.mtl`, `<stem>.png`). Each file is written atomically.
void save_mesh_obj(const std::filesystem::path& obj_path, const TriangleMesh& mesh);

}  // namespace vbic::io
