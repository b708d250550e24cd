#include "support/test_meshes.hpp"

namespace vbic::testing {

io::TriangleMesh grid_mesh(double a, double b, int nu, int nv, const std::function<Eigen::Vector3d(double, double)>& point) {
  io::TriangleMesh mesh;
  for (int i = 0; i <= nu; ++i) {
    for (int j = 0; j <= nv; ++j) mesh.positions.push_back(point(-a + 2 * a * i / nu, -b + 2 * b * j / nv).cast<float>());
  }
  const auto at = [nv](int i, int j) { return i * (nv + 1) + j; };
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      mesh.triangles.emplace_back(at(i, j), at(i + 1, j + 1), at(i + 1, j));
      mesh.triangles.emplace_back(at(i, j), at(i, j + 1), at(i + 1, j + 1));
    }
  }
  return mesh;
}

io::TriangleMesh wall_facing_plus_x(double size_m, int cells) {
  // ∂u = −y, ∂v = z: the triangles face z × (−y) = +x.
  return grid_mesh(0.5 * size_m, 0.5 * size_m, cells, cells, [](double u, double v) { return Eigen::Vector3d(0.0, -u, v); });
}

}  // namespace vbic::testing
