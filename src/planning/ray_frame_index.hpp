#pragma once
// Internal: the cloud expressed in a frame whose z axis is the projection direction, with a
// 2D k-d tree (nanoflann) over the (x, y) coordinates. A disc query around a ray's (x, y) is
// exactly the paper's selection cylinder (Sec. III-A); a 3D ball around any point on a ray is
// contained in the cylinder of the same radius, so the one index also answers 3D ball and
// k-nearest queries around footpoints without a second tree.

#include "vbic/geometry/point_cloud.hpp"

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace vbic::planning::detail {

/// A cloud point in the ray frame R: (x, y) across the ray, z = t along it.
struct RayPoint {
  Eigen::Vector3d q;
  int index;  // into the original cloud
};

class RayFrameIndex {
 public:
  /// `direction` must be finite and non-zero (checked by the caller).
  RayFrameIndex(const geometry::PointCloud& cloud, const Eigen::Vector3d& direction);
  ~RayFrameIndex();
  RayFrameIndex(const RayFrameIndex&) = delete;
  RayFrameIndex& operator=(const RayFrameIndex&) = delete;

  /// Rotation R_RW taking world coordinates to the ray frame (rows: a1, a2, n).
  [[nodiscard]] const Eigen::Matrix3d& R_RW() const { return R_RW_; }
  [[nodiscard]] const std::vector<Eigen::Vector3d>& points() const { return q_; }
  [[nodiscard]] std::size_t size() const { return q_.size(); }

  /// Indices of the points whose (x, y) lie within `radius` of (x, y) (the selection cylinder).
  void cylinder(double x, double y, double radius, std::vector<int>& out) const;
  /// Indices of the points within 3D distance `radius` of q_R (a point in the ray frame).
  void ball(const Eigen::Vector3d& q_R, double radius, std::vector<int>& out) const;
  /// Indices of the k points nearest q_R in 3D (fewer only if the cloud is smaller),
  /// found by growing a ball from `initial_radius`.
  void nearest(const Eigen::Vector3d& q_R, int k, double initial_radius, std::vector<int>& out) const;
  /// Distance from point i to its nearest other point in 3D, searched among 2D neighbours.
  [[nodiscard]] double nearest_neighbour_distance(int i) const { return neighbour_distances(i, 1).nearest; }
  /// From one query of 2D candidates: the distance from point i to its nearest other point at
  /// a distance > 0, and to its k-th nearest other point (k ≤ 16; infinity when fewer).
  struct NeighbourDistances {
    double nearest;
    double kth;
  };
  [[nodiscard]] NeighbourDistances neighbour_distances(int i, int k) const;

 private:
  struct Tree;
  Eigen::Matrix3d R_RW_;
  std::vector<Eigen::Vector3d> q_;
  std::unique_ptr<Tree> tree_;
};

}  // namespace vbic::planning::detail
