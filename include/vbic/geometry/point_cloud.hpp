#pragma once
/// \file
/// An unorganized point cloud: positions in one frame, metres.

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace vbic::geometry {

/// Positions p_WPi of the points Pi of an unorganized cloud, expressed in one frame W (metres).
/// Plain data: no invariant beyond what `validate_point_cloud` checks at an API boundary.
struct PointCloud {
  std::vector<Eigen::Vector3d> points;

  [[nodiscard]] std::size_t size() const { return points.size(); }
  [[nodiscard]] bool empty() const { return points.empty(); }
};

/// Axis-aligned bounds of a cloud.
struct Bounds3 {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  [[nodiscard]] double diagonal() const { return (max - min).norm(); }
};

/// The largest coordinate magnitude a cloud may hold at an API boundary (metres): far beyond
/// any scene a robot works in, and far below where squares of coordinate differences overflow.
inline constexpr double kMaxCoordinate_m = 1.0e6;

/// Throws std::invalid_argument naming `what` when the cloud is empty or holds a coordinate
/// that is not finite or beyond ±kMaxCoordinate_m (the message gives the index of the first bad
/// point).
void validate_point_cloud(const PointCloud& cloud, const char* what = "point cloud");

/// Bounds of a non-empty cloud. Throws std::invalid_argument when the cloud is empty or a
/// coordinate is not finite (naming the point).
[[nodiscard]] Bounds3 bounds_of(const PointCloud& cloud);

}  // namespace vbic::geometry
