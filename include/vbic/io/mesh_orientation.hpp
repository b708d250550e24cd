#pragma once
/// \file
/// Consistent orientation of a triangle mesh's faces, as exported and scanned meshes often lack
/// it: faces wound away from their vertex normals, closed meshes inside out, a few faces flipped.
/// The contact (one-sided in ODE) and the renderer's culling of closed meshes need faces that
/// wind counter-clockwise seen from outside (TriangleMesh::triangles).

#include "vbic/io/triangle_mesh.hpp"

#include <string>
#include <vector>

namespace vbic::io {

/// What `analyse_orientation` found: the mesh's connected parts (over edges shared by exactly two
/// triangles, vertices welded by position) and which triangles turn to orient every part.
struct MeshOrientation {
  int components = 0;         ///< connected parts
  int closed_components = 0;  ///< parts without a boundary edge
  int reversed_components = 0;  ///< parts turned as a whole: inside out (closed) or wound against their normals (open)
  long flipped_triangles = 0;   ///< triangles that turn, in all
  long boundary_edges = 0;      ///< edges of one triangle
  long non_manifold_edges = 0;  ///< edges of three or more triangles
  /// Empty when orientable: otherwise why not (a Möbius-like part, or the non-manifold edges).
  std::string problem;
  std::vector<bool> flip;  ///< per triangle: turns (its second and third vertex swap)
  std::vector<bool> flip_normals;  ///< per vertex: its normal turns (a closed part whose normals point inwards)

  [[nodiscard]] bool closed() const { return components > 0 && closed_components == components; }
  [[nodiscard]] bool orientable() const { return problem.empty(); }
  [[nodiscard]] bool changes() const;
  /// One line for the log, e.g. "20160 of 20160 triangles turned: 1 open part wound against its
  /// vertex normals"; empty when nothing changes.
  [[nodiscard]] std::string summary(std::size_t triangle_count) const;
};

/// For each vertex, the first vertex at the same position up to 1e-6 of the mesh's diagonal (a
/// grid of that cell size): uv seams and poles duplicate a surface's vertices, not always bit for
/// bit. Welding errs towards keeping two copies apart (rounded into neighbouring cells) or joins
/// vertices closer than a micrometre per metre. `mesh` must have a vertex.
[[nodiscard]] std::vector<int> weld_by_position(const TriangleMesh& mesh);

/// Finds how to orient `mesh` consistently: within a part every shared edge is traversed once in
/// each direction (a breadth-first pass from each part's first triangle), then each part as a
/// whole faces outwards: a closed part by its signed volume (> 0), an open one by its vertex
/// normals where it has them (the sum over its triangles of face normal · vertex normals > 0),
/// else by the majority of its triangles as they were. A closed part's vertex normals that then
/// point inwards are turned too. Changes nothing; a mesh whose parts agree already gives
/// `changes() == false`. Vertices are welded on a grid of 1e-6 of the mesh's diagonal (uv seams
/// duplicate them). Throws std::invalid_argument when `mesh` fails TriangleMesh::validate.
[[nodiscard]] MeshOrientation analyse_orientation(const TriangleMesh& mesh);

/// Applies `analyse_orientation`'s result to `mesh` and returns it. Throws std::invalid_argument
/// naming the problem when the mesh cannot be oriented consistently (a part that is a Möbius
/// strip or passes through itself, or an edge shared by three or more triangles), or `mesh`
/// fails TriangleMesh::validate.
MeshOrientation orient_consistently(TriangleMesh& mesh);

}  // namespace vbic::io
