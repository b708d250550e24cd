#pragma once
/// \file
/// The result of projecting one curve sample onto a point cloud.

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <string_view>

namespace vbic::planning {

/// Why a footpoint is or is not usable. Every sample reports one; only `ok` carries a point.
enum class FootpointStatus : std::uint8_t {
  ok,              ///< footpoint and normal are valid
  miss,            ///< no surface near the ray (it passes beside the cloud)
  hole,            ///< a surface surrounds the ray but is not sampled where the ray crosses it
  edge,            ///< the ray crosses the fitted surface beyond the edge of the sampled part
  grazing,         ///< the ray is nearly parallel to the surface (Sec. V): crossing ill-defined
  too_few_points,  ///< points near the ray, but too few to fit a surface
  no_convergence,  ///< the iteration did not settle
};

/// Lower-case name used in CSV output (`ok`, `miss`, `hole`, ...).
[[nodiscard]] std::string_view to_string(FootpointStatus status);

/// One projected curve sample. When `status != ok`, `p_WF` and `n_WF` are NaN.
struct Footpoint {
  FootpointStatus status = FootpointStatus::miss;
  Eigen::Vector3d p_WF = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  /// Unit surface normal at the footpoint, oriented against the projection direction
  /// (n_WF · direction < 0), i.e. pointing out of the surface towards the robot.
  Eigen::Vector3d n_WF = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double ray_parameter = std::numeric_limits<double>::quiet_NaN();  ///< t̃ of eq. (1), metres
  /// Uncertainty of the normal's direction (radians, per tangent axis, RMS): the root mean
  /// squared error of the local jet it comes from, its noise (the least-squares slope's, from
  /// the points' residual scatter) and its estimated bias from curvature that changes across
  /// the neighbourhood (the cubic terms a quadric cannot follow). `fit` only; NaN for `dp` /
  /// `dp_full` and when not ok.
  double normal_sigma_rad = std::numeric_limits<double>::quiet_NaN();
  int points_used = 0;   ///< cloud points that supported the estimate
  int iterations = 0;    ///< iterations the method took
  [[nodiscard]] bool ok() const { return status == FootpointStatus::ok; }
};

}  // namespace vbic::planning
