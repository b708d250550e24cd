#pragma once
/// \file
/// Directed projection of curve samples onto an unorganized point cloud (seed paper
/// Sec. II-C, eqs. (1)-(6), Algorithm 1, and Sec. III-A), and the surface normal at each
/// footpoint (Sec. II-C).

#include "vbic/geometry/point_cloud.hpp"
#include "vbic/planning/footpoint.hpp"
#include "vbic/planning/projection_trace.hpp"

#include <Eigen/Core>

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace vbic::planning {

/// How a footpoint is found along its ray.
enum class ProjectionMethod {
  /// Default. Selection cylinder around the ray, first surface-like layer along it, then a
  /// local quadric fit intersected with the ray; the normal is the fitted surface's. The fit is
  /// a trimmed least-squares quadric when its residuals show one clean sheet with the cloud's
  /// noise around the ray, else a robust mixture (a uniform background and an optional second
  /// sheet). Scales from the data.
  fit,
  /// The paper's method as written: Azariadis-Sapidis iteration, eqs. (1)-(6), on the points
  /// of the selection cylinder (re-initialised with the whole cloud when empty), with the
  /// adaptive rejection of the furthest (back-side) points; normal from a k-nearest tangent
  /// plane (Rusu). Our choices where the paper leaves them open: the cuts never leave fewer
  /// than `min_points` (the iteration then stops with the current set), and ε comes from the
  /// noise (see `tolerance_m`). At the paper's scales (metres, a cylinder of millimetres)
  /// eq. (5)'s weights are 1 to within 1e-4, so eq. (3) is an unweighted mean of the working
  /// set and only eq. (6)'s ranking of the weights (by |e|² |e ∧ n̂|²) acts.
  dp,
  /// The original full-cloud directed projection [18] (no cylinder, no back-side rejection):
  /// a baseline, O(N) per iteration.
  dp_full,
};

[[nodiscard]] std::string_view to_string(ProjectionMethod method);
/// Parses `fit`, `dp` or `dp_full` (also `dp-full`); throws std::invalid_argument otherwise.
[[nodiscard]] ProjectionMethod parse_projection_method(std::string_view text);

/// Parameters of the projection. Zero means "derive from the cloud" (see `resolved()`).
struct ProjectionParams {
  ProjectionMethod method = ProjectionMethod::fit;
  /// Selection-cylinder radius ρ (m). 0: four times the cloud's median point spacing.
  double cylinder_radius_m = 0;
  /// Floor of the stopping threshold ε on the footpoint's motion (m). 0: 1e-3 of the point
  /// spacing. Every method also stops once a step is within the noise of its own estimate:
  /// dp / dp_full use ε = max(tolerance_m, σ/√|C_k|), the standard error of the working set's
  /// mean, σ the cloud's noise (CloudScale::noise_m); a fixed ε of micrometres against
  /// millimetres of noise would go on cutting the set down to its last few points.
  double tolerance_m = 0;
  /// Iteration cap j_max (dp) or refit cap (fit).
  int max_iterations = 30;
  /// Fewest points a surface estimate may rest on.
  int min_points = 10;
  /// A ray whose angle to the surface normal exceeds this is `grazing` (degrees, (0, 90)).
  double max_incidence_deg = 80;
  /// fit: neighbourhood points aimed for before the noise is known.
  int neighbourhood_points = 60;
  /// fit: the neighbourhood grows until the normal's expected noise is below this (degrees).
  double target_normal_noise_deg = 0.25;
  /// dp / dp_full: neighbours of the tangent-plane normal (Rusu), as in the paper.
  int normal_neighbours = 30;
  /// Points further than this behind the curve plane are ignored (m). 0: the cylinder radius.
  double behind_plane_m = 0;

  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

/// Statistics of a cloud that set the derived defaults.
struct CloudScale {
  double median_spacing_m = 0;  ///< median distance from a point to its nearest neighbour
  double extent_m = 0;          ///< bounding-box diagonal
  /// Median thickness (std across the local plane) of 24-point neighbourhoods: the noise.
  double noise_m = 0;
};

/// Projects points along one direction onto one cloud. Construction copies the cloud into a
/// frame aligned with the direction and buckets it in a 2D grid across the ray (O(N)); each
/// projection then costs about that of a few local queries. Immutable after construction: `project` may be called
/// from several threads at once.
class DirectedProjector {
 public:
  /// Throws std::invalid_argument for a cloud with fewer than `params.min_points` points, a
  /// coordinate that is not finite or beyond ±geometry::kMaxCoordinate_m, a zero or non-finite
  /// direction (or one whose norm overflows), or invalid parameters.
  DirectedProjector(const geometry::PointCloud& cloud, const Eigen::Vector3d& direction,
                    const ProjectionParams& params = {});
  ~DirectedProjector();
  DirectedProjector(DirectedProjector&&) noexcept;
  DirectedProjector& operator=(DirectedProjector&&) noexcept;

  /// Footpoint of the ray p_WS + t̃ n̂ (eq. (1)). Throws std::invalid_argument if p_WS is not
  /// finite; every other outcome is reported in the footpoint's status.
  [[nodiscard]] Footpoint project(const Eigen::Vector3d& p_WS) const;
  /// As project(p_WS), and for `dp` / `dp_full` the iterations it took written into `*trace`
  /// (replacing what it held; projection_trace.hpp): the same footpoint, bit for bit. A null
  /// `trace` is project(p_WS). Throws std::invalid_argument as project(p_WS) does, and for a
  /// trace asked of the `fit` method, which is no iteration of eqs. (3)-(6).
  [[nodiscard]] Footpoint project(const Eigen::Vector3d& p_WS, DirectedProjectionTrace* trace) const;
  [[nodiscard]] std::vector<Footpoint> project(const std::vector<Eigen::Vector3d>& p_WS) const;

  /// Parameters with every derived default filled in.
  [[nodiscard]] const ProjectionParams& params() const;
  [[nodiscard]] const CloudScale& scale() const;
  [[nodiscard]] const Eigen::Vector3d& direction() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vbic::planning
