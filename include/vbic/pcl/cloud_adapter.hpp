#pragma once
/// \file
/// vbic for a PCL program (optional: the `vbic::pcl` target, built when PCL is found): any
/// `pcl::PointCloud<PointT>` with x, y, z into vbic's cloud, and the footpoints back as a
/// `pcl::PointCloud<pcl::PointNormal>` with their status beside it. The planner in three lines:
///
///     const auto map = vbic::pcl_adapter::from_pcl(*pcl_cloud);          // NaN points dropped, counted
///     const vbic::planning::DirectedProjector projector(map.cloud, plane.direction);
///     const auto plan = vbic::pcl_adapter::to_pcl(projector.project(starts_W));
///
/// This header includes PCL's: only a program that wants PCL includes it (the library does not).
#include "vbic/geometry/point_cloud.hpp"
#include "vbic/planning/footpoint.hpp"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace vbic::pcl_adapter {

struct ConvertedCloud {
  geometry::PointCloud cloud;  ///< the finite points, in the input's order
  std::size_t dropped_non_finite = 0;  ///< points with a NaN or infinite coordinate (an organized cloud's missing pixels)
};

/// The xyz of every finite point of `in`. Organized clouds (a depth camera's, width × height with
/// NaN where a pixel has no depth) give their valid points; the NaNs are counted, not an error.
/// Throws std::invalid_argument for a point beyond ±1e6 m (geometry::kMaxCoordinate_m), naming
/// its index.
template <class PointT>
[[nodiscard]] ConvertedCloud from_pcl(const ::pcl::PointCloud<PointT>& in) {
  ConvertedCloud out;
  out.cloud.points.reserve(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    const PointT& q = in[i];
    const Eigen::Vector3d p(q.x, q.y, q.z);
    if (!p.allFinite()) {
      ++out.dropped_non_finite;
      continue;
    }
    if (p.cwiseAbs().maxCoeff() > geometry::kMaxCoordinate_m) {
      throw std::invalid_argument("pcl_adapter::from_pcl: point " + std::to_string(i) + " lies beyond ±1e6 m");
    }
    out.cloud.points.push_back(p);
  }
  return out;
}

struct FootpointCloud {
  /// One point per footpoint, in order (so index k is the curve's sample k): position and
  /// normal where the footpoint is ok, NaN where not; `curvature` holds the normal's σ (rad).
  ::pcl::PointCloud<::pcl::PointNormal> points;
  std::vector<planning::FootpointStatus> status;  ///< beside it, per sample
};

/// The footpoints as PCL points (an unorganized cloud of footpoints.size() × 1, `is_dense` only
/// when every footpoint is ok).
[[nodiscard]] inline FootpointCloud to_pcl(const std::vector<planning::Footpoint>& footpoints) {
  FootpointCloud out;
  out.points.resize(footpoints.size());
  out.points.width = static_cast<std::uint32_t>(footpoints.size());
  out.points.height = 1;
  out.points.is_dense = true;
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t k = 0; k < footpoints.size(); ++k) {
    const planning::Footpoint& f = footpoints[k];
    ::pcl::PointNormal& q = out.points[k];
    out.status.push_back(f.status);
    if (!f.ok()) {
      q.x = q.y = q.z = q.normal_x = q.normal_y = q.normal_z = q.curvature = kNaN;
      out.points.is_dense = false;
      continue;
    }
    q.x = static_cast<float>(f.p_WF.x());
    q.y = static_cast<float>(f.p_WF.y());
    q.z = static_cast<float>(f.p_WF.z());
    q.normal_x = static_cast<float>(f.n_WF.x());
    q.normal_y = static_cast<float>(f.n_WF.y());
    q.normal_z = static_cast<float>(f.n_WF.z());
    q.curvature = static_cast<float>(f.normal_sigma_rad);
  }
  return out;
}

}  // namespace vbic::pcl_adapter
