#pragma once
/// \file
/// Distances to the true target surface, for the metrics the paper could not have: the map
/// points' error, the footpoints' error and the normals' error against the mesh the simulator
/// used. Exact closest points on triangles, pruned by bounding spheres.

#include "vbic/geometry/se3.hpp"
#include "vbic/io/triangle_mesh.hpp"

#include <Eigen/Core>

#include <vector>

namespace vbic::scenario {

struct ClosestPoint {
  double distance_m = 0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d n_W = Eigen::Vector3d::UnitZ();  ///< the surface normal there (vertex normals interpolated; face normal without them)
};

class MeshGroundTruth {
 public:
  /// The mesh placed at X_WT. Throws std::invalid_argument for an invalid mesh or pose.
  MeshGroundTruth(const io::TriangleMesh& mesh, const geometry::Posed& X_WT);
  /// Throws std::invalid_argument for a non-finite point.
  [[nodiscard]] ClosestPoint closest(const Eigen::Vector3d& p_W) const;

 private:
  struct Triangle {
    Eigen::Vector3d a, b, c;
    Eigen::Vector3d na, nb, nc;
    Eigen::Vector3d centre;
    double radius;
  };
  std::vector<Triangle> triangles_;
};

}  // namespace vbic::scenario
