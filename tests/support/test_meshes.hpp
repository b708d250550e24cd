#pragma once
// Triangle meshes of analytic surfaces for the simulator's tests and benchmarks.

#include "vbic/io/triangle_mesh.hpp"

#include <Eigen/Core>

#include <functional>

namespace vbic::testing {

/// A grid over u ∈ [−a, a], v ∈ [−b, b] of nu × nv cells mapped onto a surface by point(u, v).
/// Its triangles face ∂v × ∂u (an open grid: the simulator makes it solid from both sides).
[[nodiscard]] io::TriangleMesh grid_mesh(double a, double b, int nu, int nv,
                                         const std::function<Eigen::Vector3d(double u, double v)>& point);

/// A square wall of side `size_m` in the plane x = 0 of its frame, facing +x, `cells` per side.
[[nodiscard]] io::TriangleMesh wall_facing_plus_x(double size_m, int cells);

}  // namespace vbic::testing
