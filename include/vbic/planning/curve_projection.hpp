#pragma once
/// \file
/// A whole curve projected onto a cloud (the paper's Sec. III-A): every sample of the curve,
/// placed on its plane in W, cast along the plane's direction n̂ onto the cloud. A second
/// projector may fill what the first misses, e.g. a dense stereo cloud under the holes of a
/// bundle-adjusted feature map, whose points and normals are the better ones where it has any.
/// Where the first's normal is uncertain beyond a bound (its σ, Footpoint::normal_sigma_rad),
/// the second's is taken if it is surer, e.g. after a closer look has made the dense cloud finer.
///
///     const CurveProjection p = project_curve(samples, plane, feature_map_projector, &dense_projector);
///     write_projection_table(out, p.theta, p.starts_W, p.footpoints);
#include "vbic/planning/curve_plane.hpp"
#include "vbic/planning/curve_sampling.hpp"
#include "vbic/planning/directed_projection.hpp"
#include "vbic/planning/footpoint.hpp"

#include <Eigen/Core>

#include <limits>
#include <vector>

namespace vbic::planning {

struct CurveProjection {
  std::vector<double> theta;               ///< each sample's curve parameter
  std::vector<Eigen::Vector3d> starts_W;   ///< the samples on the curve plane, in W
  std::vector<Footpoint> footpoints;       ///< one per sample, in order
  int from_fallback = 0;                   ///< footpoints the fallback found where the primary found none
  int surer_from_fallback = 0;             ///< footpoints the fallback replaced for a surer normal
  int uncertain = 0;                       ///< ok footpoints whose normal's σ is still above the bound
};

/// Projects the samples along plane.direction with `primary`, and with `fallback` (if given)
/// where `primary` finds no surface, or where its normal's σ exceeds `max_normal_sigma_rad` and
/// the fallback's is smaller (a normal without a σ, as `dp` gives, is never replaced). `threads`
/// workers share the samples; the result does not depend on their number. Throws
/// std::invalid_argument for threads outside [1, 256], a max_normal_sigma_rad that is NaN or
/// <= 0 (infinity: no bound), a projector built along another direction than the plane's, or a
/// sample that is not finite in W (an origin or a curve too large), naming the sample.
[[nodiscard]] CurveProjection project_curve(const std::vector<CurveSample>& samples, const CurvePlane& plane,
                                            const DirectedProjector& primary, const DirectedProjector* fallback = nullptr,
                                            int threads = 1,
                                            double max_normal_sigma_rad = std::numeric_limits<double>::infinity());

}  // namespace vbic::planning
