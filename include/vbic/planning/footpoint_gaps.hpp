#pragma once
/// \file
/// Runs of footpoints that are not ok between ok neighbours, on an open path: a map's holes
/// under the curve. A mission can bridge a short one (the tool slides over a gap narrower than
/// its contact patch) or look at it again from closer to fill it. Both keep every footpoint on
/// its own ray (eq. (1)): only the depth along the ray comes from the neighbours.

#include "vbic/planning/footpoint.hpp"

#include <Eigen/Core>

#include <vector>

namespace vbic::planning {

/// Fills each run of failed footpoints whose ok neighbours on both sides are at most `max_gap_m`
/// apart (their chord) by interpolating the neighbours' depth along the ray and their normals,
/// linearly in the sample index. A run at either end of the path, or a longer one, stays as it
/// is; so do runs of any status (a bridge needs no reason, only its length). Bridged footpoints
/// are ok with `points_used = 0` (no cloud point supports them). Returns how many were filled;
/// max_gap_m = 0 fills none. `starts_W[k]` is the ray start of footpoint k, `direction_W` the
/// projection direction (any length > 0 whose square is finite). Throws std::invalid_argument for
/// mismatched sizes, non-finite input (ray starts, ok footpoints, the direction, the gap) or a
/// negative gap.
int bridge_gaps(const std::vector<Eigen::Vector3d>& starts_W, const Eigen::Vector3d& direction_W,
                std::vector<Footpoint>& footpoints, double max_gap_m);

/// Where the surface is expected under each run of footpoints that more views of the surface can
/// change: on the run's middle ray, at the mean depth of its ok neighbours along the ray. Such a
/// run holds `miss` and `hole` footpoints, and `edge` ones too when it has ok neighbours on both
/// sides (the surface goes on past it: the edge of a hole in the cloud, not of the target). Runs
/// with no ok neighbour (at an open path's end) are skipped. Empty when any other footpoint
/// failed (an edge at the path's end, a grazing ray, ...: looking again does not change those),
/// when no footpoint is ok, or when more than `max_runs` runs remain (scattered failures are not
/// a few holes). Throws std::invalid_argument for mismatched
/// sizes, non-finite input (as bridge_gaps) or max_runs < 1.
[[nodiscard]] std::vector<Eigen::Vector3d> hole_look_points(const std::vector<Eigen::Vector3d>& starts_W,
                                                            const Eigen::Vector3d& direction_W,
                                                            const std::vector<Footpoint>& footpoints, int max_runs);

/// Where a closer look could make uncertain normals surer: the middle footpoint of each run of
/// ok footpoints whose normal's σ exceeds `max_normal_sigma_rad` (a NaN σ is not uncertain),
/// at most `max_runs` of them, the runs with the largest σ first, then in path order. Empty when
/// none is uncertain. Throws std::invalid_argument for max_normal_sigma_rad NaN or <= 0 or
/// max_runs < 1.
[[nodiscard]] std::vector<Eigen::Vector3d> uncertain_look_points(const std::vector<Footpoint>& footpoints,
                                                                 double max_normal_sigma_rad, int max_runs);

}  // namespace vbic::planning
