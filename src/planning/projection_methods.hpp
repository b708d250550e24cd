#pragma once
// Internal: the projection methods, working in the ray frame of a RayFrameIndex (the ray is
// q_S + t e_z). Results are in that frame; the caller maps them back to the world.

#include "ray_frame_index.hpp"
#include "vbic/planning/directed_projection.hpp"
#include "vbic/planning/projection_trace.hpp"

namespace vbic::planning::detail {

// The half-space behind the front sheet of two found along a ray (a thin plate's far face):
// points with normal · p > offset (ray frame) are left out of the local fits.
struct FarSheetClip {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, pointing away from the viewer
  double offset = 0;
};

struct ProjectionContext {
  const RayFrameIndex& index;
  const ProjectionParams& params;  // resolved: no zero defaults left
  const CloudScale& scale;
  const FarSheetClip* clip = nullptr;  // fit: set while a run with a far twin is tried
};

[[nodiscard]] Footpoint project_fit(const ProjectionContext& ctx, const Eigen::Vector3d& q_S);
/// `full_cloud`: the original DP on the whole cloud; otherwise the paper's modified DP.
/// `trace`, when given, receives the working set and the iterations (its points, iterations and
/// whole_cloud are written; the caller fills the rest); null costs nothing.
[[nodiscard]] Footpoint project_dp(const ProjectionContext& ctx, const Eigen::Vector3d& q_S,
                                   bool full_cloud, DirectedProjectionTrace* trace = nullptr);
/// Rusu's least-squares tangent plane through the k nearest neighbours of q (Sec. II-C),
/// oriented against +z (the projection direction). NaN when fewer than 3 neighbours exist.
[[nodiscard]] Eigen::Vector3d tangent_plane_normal(const ProjectionContext& ctx, const Eigen::Vector3d& q, int k);

}  // namespace vbic::planning::detail
