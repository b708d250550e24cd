// TriangleMesh::validate(): the checks every consumer (renderer, contact, metrics) relies on,
// done once where a mesh enters, so that they can index without checking.
#include "vbic/io/triangle_mesh.hpp"

#include "vbic/geometry/point_cloud.hpp"

#include <Eigen/Geometry>

#include <stdexcept>
#include <string>

namespace vbic::io {
namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument("triangle mesh: " + what); }

template <typename Vectors>
void check_attribute(const Vectors& values, std::size_t vertex_count, const char* name) {
  if (values.empty()) return;
  if (values.size() != vertex_count) {
    fail(std::string(name) + ": expected " + std::to_string(vertex_count) + " (one per position), got " +
         std::to_string(values.size()));
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!values[i].allFinite()) fail(std::string(name) + " " + std::to_string(i) + " is not finite");
  }
}

}  // namespace

void TriangleMesh::validate() const {
  if (positions.empty() || triangles.empty()) {
    fail("degenerate: " + std::to_string(positions.size()) + " positions and " + std::to_string(triangles.size()) +
         " triangles (expected at least 3 and 1)");
  }
  for (std::size_t i = 0; i < positions.size(); ++i) {
    if (!positions[i].allFinite()) fail("position " + std::to_string(i) + " is not finite");
    // Far beyond any target, and where areas, normals and distances computed in float overflow.
    if (positions[i].cwiseAbs().maxCoeff() > geometry::kMaxCoordinate_m) {
      fail("position " + std::to_string(i) + " is beyond ±1e6 m (geometry::kMaxCoordinate_m)");
    }
  }
  check_attribute(normals, positions.size(), "normals");
  check_attribute(uvs, positions.size(), "uvs");
  const auto n = static_cast<int>(positions.size());
  double area_m2 = 0;
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const Eigen::Vector3i& f = triangles[t];
    for (int k = 0; k < 3; ++k) {
      if (f[k] < 0 || f[k] >= n) {
        fail("triangle " + std::to_string(t) + " has vertex index " + std::to_string(f[k]) + ", expected 0.." +
             std::to_string(n - 1));
      }
    }
    if (f[0] == f[1] || f[1] == f[2] || f[2] == f[0]) fail("triangle " + std::to_string(t) + " repeats a vertex");
    area_m2 += 0.5 * (positions[f[1]] - positions[f[0]]).cross(positions[f[2]] - positions[f[0]]).cast<double>().norm();
  }
  if (!(area_m2 > 0)) fail("degenerate: all triangles have zero area");
  // Sizes are checked positive first: (size_t)(−2) · (−2) · 3 wraps round to 12.
  if (!texture.empty() && (texture.width < 0 || texture.height < 0 ||
                           texture.rgb.size() != static_cast<std::size_t>(texture.width) * texture.height * 3)) {
    fail("texture: " + std::to_string(texture.rgb.size()) + " bytes for " + std::to_string(texture.width) + " x " +
         std::to_string(texture.height) + " RGB pixels");
  }
  if (!diffuse_rgb.allFinite() || diffuse_rgb.minCoeff() < 0 || diffuse_rgb.maxCoeff() > 1) {
    fail("diffuse_rgb: expected values in [0, 1]");
  }
}

}  // namespace vbic::io
