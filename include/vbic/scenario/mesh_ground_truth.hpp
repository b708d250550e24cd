#pragma once
/// \file
/// Distances to the true target surface, for the metrics the paper could not have: the map
/// points' error, the footpoints' error and the normals' error against the mesh the simulator
/// used. Exact closest points on triangles, found through a bounding-volume hierarchy
/// (geometry/triangle_bvh.hpp) with the very answer of a loop over every triangle.

#include "vbic/geometry/se3.hpp"
#include "vbic/geometry/triangle_bvh.hpp"
#include "vbic/io/triangle_mesh.hpp"

#include <Eigen/Core>

#include <memory>
#include <span>
#include <vector>

namespace vbic::scenario {

struct ClosestPoint {
  double distance_m = 0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d n_W = Eigen::Vector3d::UnitZ();  ///< the surface normal there (vertex normals interpolated; face normal without them)
};

class MeshGroundTruth {
 public:
  /// The mesh placed at X_WT. Throws std::invalid_argument for an invalid mesh or pose, or a
  /// mesh placed beyond ±1e6 m (geometry::TriangleBvh's bound).
  MeshGroundTruth(const io::TriangleMesh& mesh, const geometry::Posed& X_WT);
  /// Throws std::invalid_argument for a point that is not finite or beyond ±1e150 m (where
  /// squared distances overflow; geometry::TriangleBvh).
  [[nodiscard]] ClosestPoint closest(const Eigen::Vector3d& p_W) const;
  /// `closest` of every point, in order, on up to `threads` threads (1 to 64); the same answers
  /// for any count. Throws std::invalid_argument for a bad count or a point as closest() does.
  [[nodiscard]] std::vector<ClosestPoint> closest(std::span<const Eigen::Vector3d> p_W, int threads = 1) const;
  /// The loop over every triangle (pruned by bounding spheres) that `closest` replaced, kept as
  /// its reference in tests and benchmarks. Throws std::invalid_argument for a non-finite point.
  [[nodiscard]] ClosestPoint closest_brute_force(const Eigen::Vector3d& p_W) const;

 private:
  struct Triangle {
    Eigen::Vector3d a, b, c;
    Eigen::Vector3d na, nb, nc;
    Eigen::Vector3d centre;
    double radius;
  };
  [[nodiscard]] ClosestPoint from_hit(const geometry::TriangleHit& hit) const;

  std::vector<Triangle> triangles_;
  std::unique_ptr<geometry::TriangleBvh> bvh_;
};

}  // namespace vbic::scenario
