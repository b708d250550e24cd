#pragma once
// Internal: the projection methods, working in the ray frame of a RayFrameIndex (the ray is
// q_S + t e_z). Results are in that frame; the caller maps them back to the world.

#include "ray_frame_index.hpp"
#include "vbic/planning/directed_projection.hpp"

namespace vbic::planning::detail {

struct ProjectionContext {
  const RayFrameIndex& index;
  const ProjectionParams& params;  // resolved: no zero defaults left
  const CloudScale& scale;
};

[[nodiscard]] Footpoint project_fit(const ProjectionContext& ctx, const Eigen::Vector3d& q_S);
/// `full_cloud`: the original DP on the whole cloud; otherwise the paper's modified DP.
[[nodiscard]] Footpoint project_dp(const ProjectionContext& ctx, const Eigen::Vector3d& q_S,
                                   bool full_cloud);
/// Rusu's least-squares tangent plane through the k nearest neighbours of q (Sec. II-C),
/// oriented against +z (the projection direction). NaN when fewer than 3 neighbours exist.
[[nodiscard]] Eigen::Vector3d tangent_plane_normal(const ProjectionContext& ctx, const Eigen::Vector3d& q, int k);

}  // namespace vbic::planning::detail
