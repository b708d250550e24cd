#pragma once
/// \file
/// Smoothing of projected footpoints along the path, before the trajectory is built from them.
/// A map's local errors (a stereo bump of 2–3 mm, a normal 5° off at one sample) become steps
/// of the desired pose that a tool pressing at 5 cm/s feels as a knock; the tool's contact
/// patch and the controller cannot follow detail finer than about a centimetre anyway.
///
/// Each ok footpoint stays on its own ray (its lateral position is the user's): only its depth
/// along the ray and its normal are replaced by a local linear fit over the ok neighbours,
/// weighted by a Gaussian of the arc length along the path (σ), which leaves a linear trend
/// untouched (no shrinking at the ends of an open path, no bias on a tilted plane) and on a
/// surface of curvature κ biases the depth by about κ σ² / 2. Samples that are not ok are
/// neither changed nor used.

#include "vbic/planning/footpoint.hpp"

#include <Eigen/Core>

#include <vector>

namespace vbic::planning {

/// `starts_W[k]` is the ray start of footpoint k, `direction_W` the projection direction (any
/// length > 0). `closed`: the path wraps around (its last sample is next to its first).
/// sigma_m = 0 returns the footpoints unchanged. Throws std::invalid_argument for mismatched
/// sizes, non-finite input (ray starts, ok footpoints, the direction, σ), a negative σ, or a
/// path so long its arc length overflows.
[[nodiscard]] std::vector<Footpoint> smooth_along_path(const std::vector<Eigen::Vector3d>& starts_W,
                                                       const Eigen::Vector3d& direction_W,
                                                       const std::vector<Footpoint>& footpoints, double sigma_m,
                                                       bool closed);

}  // namespace vbic::planning
