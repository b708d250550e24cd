#pragma once
// Measures a projection method against an analytic surface: rays on a grid in the curve
// plane, compared with the exact first crossing and normal.

#include "synthetic_surfaces.hpp"
#include "vbic/planning/directed_projection.hpp"

#include <map>
#include <string>

namespace vbic::testing {

struct ProjectionMetrics {
  int hitting_rays = 0;          // rays that cross the surface away from grazing (≤ 75°)
  int hitting_ok = 0;
  int missing_rays = 0;          // rays that cross no surface (past an edge, through a hole)
  int missing_ok = 0;            // ...yet reported ok: must be zero
  int back_side = 0;             // ok footpoints nearer a later crossing than the first
  double rms_along_ray_m = 0;    // over ok footpoints of hitting rays
  double max_along_ray_m = 0;
  double normal_mean_deg = 0;
  double normal_sigma_mean_deg = 0;  // mean of the reported Footpoint::normal_sigma_rad (NaN ones skipped)
  double normal_err_axis_rms_deg = 0;  // RMS of the normal's error per tangent axis (the same quantity)
  double normal_max_deg = 0;
  double seconds_per_footpoint = 0;
  double build_seconds = 0;
  double mean_iterations = 0;
  planning::CloudScale scale;    // what the projector derived from the cloud
  std::map<std::string, int> status_counts;  // over hitting rays
  [[nodiscard]] double ok_fraction() const { return hitting_rays ? double(hitting_ok) / hitting_rays : 0; }
};

struct RayGrid {
  int per_side = 21;         // grid of per_side² rays over the square of half-width `extent`
  double extent_m = 0;       // 0: the surface's safe radius
  bool include_misses = true;  // add a ring of rays past the surface's bounds
};

ProjectionMetrics measure_projection(const Surface& surface, const geometry::PointCloud& cloud,
                                     const planning::ProjectionParams& params, const RayGrid& grid = {});

}  // namespace vbic::testing
