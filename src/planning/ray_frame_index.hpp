#pragma once
// Internal: the cloud expressed in a frame whose z axis is the projection direction, bucketed
// in a uniform 2D grid over the (x, y) coordinates. A disc query around a ray's (x, y) is
// exactly the paper's selection cylinder (Sec. III-A); a 3D ball around any point on a ray is
// contained in the cylinder of the same radius, so the one index also answers 3D ball and
// k-nearest queries around footpoints without a second structure.
//
// The points are stored cell by cell (rows of cells one after the other), and within a cell
// in the order of a per-point rank (a hash of the point's index in the cloud). A query's result
// therefore comes out in ascending index order without a sort, and a deterministic subsample
// of any neighbourhood (the points whose rank is below a threshold) costs only what it keeps:
// each cell's scan stops at its first point ranked above the threshold.

#include "vbic/geometry/point_cloud.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace vbic::planning::detail {

class RayFrameIndex {
 public:
  /// `direction` must be finite and non-zero (checked by the caller).
  RayFrameIndex(const geometry::PointCloud& cloud, const Eigen::Vector3d& direction);
  RayFrameIndex(const RayFrameIndex&) = delete;
  RayFrameIndex& operator=(const RayFrameIndex&) = delete;

  /// Rotation R_RW taking world coordinates to the ray frame (rows: a1, a2, n).
  [[nodiscard]] const Eigen::Matrix3d& R_RW() const { return R_RW_; }
  /// The points in the ray frame, in the index's own order; every query returns positions
  /// into this vector.
  [[nodiscard]] const std::vector<Eigen::Vector3d>& points() const { return q_; }
  [[nodiscard]] std::size_t size() const { return q_.size(); }
  /// Index in the original cloud of point i.
  [[nodiscard]] int cloud_index(int i) const { return cloud_index_[static_cast<std::size_t>(i)]; }

  /// Points whose (x, y) lie within `radius` of (x, y) (the selection cylinder), ascending.
  void cylinder(double x, double y, double radius, std::vector<int>& out) const;
  /// Points within 3D distance `radius` of q_R (a point in the ray frame), ascending.
  void ball(const Eigen::Vector3d& q_R, double radius, std::vector<int>& out) const;
  /// A subsample of about `cap` of the points within `radius` of q_R: those whose rank is
  /// below a threshold, so the same point is kept in every neighbourhood it falls in. Returns
  /// the fraction of the ball's points kept (1 when it holds no more than `cap`).
  double ball_sample(const Eigen::Vector3d& q_R, double radius, std::size_t cap, std::vector<int>& out) const;
  /// The k points nearest q_R in 3D (fewer only if the cloud is smaller), by distance,
  /// found by growing a ball from `initial_radius`.
  void nearest(const Eigen::Vector3d& q_R, int k, double initial_radius, std::vector<int>& out) const;
  /// Distance from point i to its nearest other point in 3D, searched among 2D neighbours.
  [[nodiscard]] double nearest_neighbour_distance(int i) const {
    return neighbour_distances(q_[static_cast<std::size_t>(i)], 1).nearest;
  }
  /// From one set of 2D candidates around a point of the cloud (q_R, in the ray frame): the
  /// distance to its nearest other point at a distance > 0, and to its k-th nearest other
  /// point (k ≤ 16; infinity when fewer). The point itself is left out once.
  struct NeighbourDistances {
    double nearest;
    double kth;
  };
  [[nodiscard]] NeighbourDistances neighbour_distances(const Eigen::Vector3d& q_R, int k) const;

 private:
  // Calls visit(begin, end) for each run of consecutive points in the rows of cells that
  // meet the disc of `radius` around (x, y); every point of the disc lies in one of them.
  template <class Visit>
  void for_each_span(double x, double y, double radius, Visit&& visit) const;
  // Points of the ball whose rank is below `rank_limit`, ascending.
  void ball_ranked(const Eigen::Vector3d& q_R, double radius, std::uint64_t rank_limit, std::vector<int>& out) const;
  // A pseudo-random rank per cloud point, fixed by its index in the cloud: subsamples drawn by
  // rank keep the same points whichever neighbourhood they are drawn from.
  [[nodiscard]] static std::uint64_t rank_of(int cloud_index) {
    return (static_cast<std::uint64_t>(cloud_index) * 0x9E3779B97F4A7C15ull) >> 32;
  }
  [[nodiscard]] std::uint64_t rank(std::size_t i) const { return rank_of(cloud_index_[i]); }

  Eigen::Matrix3d R_RW_;
  std::vector<Eigen::Vector3d> q_;
  std::vector<int> cloud_index_;
  // The grid: cell (ix, iy) covers [x0 + ix s, x0 + (ix+1) s) × [y0 + iy s, ...); points
  // outside the grid's box are kept in its border cells. Its points are
  // q_[cell_start_[c] .. cell_start_[c + 1]) with c = iy nx + ix.
  double x0_ = 0, y0_ = 0, cell_ = 1;
  int nx_ = 1, ny_ = 1;
  std::vector<std::uint32_t> cell_start_;
};

}  // namespace vbic::planning::detail
