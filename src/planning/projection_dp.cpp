// The paper's directed projection (Sec. II-C, Algorithm 1) and its full-cloud original.
#include "projection_methods.hpp"

#include <Eigen/Geometry>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

namespace vbic::planning::detail {

Eigen::Vector3d tangent_plane_normal(const ProjectionContext& ctx, const Eigen::Vector3d& q, int k) {
  std::vector<int> nb;
  ctx.index.nearest(q, k, 2.0 * ctx.scale.median_spacing_m * std::sqrt(static_cast<double>(k)), nb);
  if (nb.size() < 3) return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  const auto& P = ctx.index.points();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i : nb) mean += P[static_cast<std::size_t>(i)];
  mean /= static_cast<double>(nb.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int i : nb) {
    const Eigen::Vector3d d = P[static_cast<std::size_t>(i)] - mean;
    C += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
  Eigen::Vector3d n = eig.eigenvectors().col(0);
  if (n.z() > 0) n = -n;  // face the side the ray comes from
  return n;
}

namespace {

// The trace's share of one iteration's cuts: which working points left and why. `slot` maps
// each working point to its entry in trace.points and becomes the kept points' map.
void record_cuts(const std::vector<double>& alpha, const std::vector<double>& dist, double alpha_lim, double d_lim,
                 int j, std::vector<int>& slot, std::vector<int>& kept_slot, DirectedProjectionTrace& trace) {
  using Cut = DirectedProjectionTrace::Cut;
  kept_slot.clear();
  for (std::size_t w = 0; w < slot.size(); ++w) {
    const bool by_weight = alpha[w] < alpha_lim, by_distance = dist[w] > d_lim;
    if (!by_weight && !by_distance) {
      kept_slot.push_back(slot[w]);
      continue;
    }
    DirectedProjectionTrace::Point& p = trace.points[static_cast<std::size_t>(slot[w])];
    p.cut = by_weight && by_distance ? Cut::weight_and_distance : by_weight ? Cut::weight : Cut::distance;
    p.removed_after = j;
  }
  slot.swap(kept_slot);
}

}  // namespace

Footpoint project_dp(const ProjectionContext& ctx, const Eigen::Vector3d& q_S, bool full_cloud,
                     DirectedProjectionTrace* trace) {
  const auto& P = ctx.index.points();
  const ProjectionParams& prm = ctx.params;
  std::vector<int> working;
  if (!full_cloud) {
    // Selection cylinder of radius ρ around the ray (Sec. III-A); empty → the whole cloud.
    ctx.index.cylinder(q_S.x(), q_S.y(), prm.cylinder_radius_m, working);
  }
  if (working.empty()) {
    working.resize(P.size());
    std::iota(working.begin(), working.end(), 0);
    if (trace) trace->whole_cloud = true;
  }
  // The trace (only when asked for): each working point's slot in trace->points, kept in step
  // with `working`, so a cut can say which point it removed. Nothing below reads it back.
  std::vector<int> slot, kept_slot;
  const Eigen::Matrix3d& R_RW = ctx.index.R_RW();
  if (trace) {
    trace->points.clear();
    trace->points.reserve(working.size());
    slot.resize(working.size());
    for (std::size_t w = 0; w < working.size(); ++w) {
      trace->points.push_back({ctx.index.cloud_index(working[w]), DirectedProjectionTrace::Cut::kept, 0});
      slot[w] = static_cast<int>(w);
    }
  }

  Footpoint fp;
  const Eigen::Vector3d n_R = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d test = q_S;
  Eigen::Vector3d proj = q_S;
  std::vector<double> alpha;
  std::vector<double> dist;
  bool converged = false;
  int j = 1;
  for (; j <= prm.max_iterations && !working.empty(); ++j) {
    alpha.resize(working.size());
    dist.resize(working.size());
    double c0 = 0;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    double alpha_max = 0;
    for (std::size_t w = 0; w < working.size(); ++w) {
      const Eigen::Vector3d& xi = P[static_cast<std::size_t>(working[w])];
      const Eigen::Vector3d e = xi - test;
      const double e2 = e.squaredNorm();
      alpha[w] = 1.0 / (1.0 + e2 * e.cross(n_R).squaredNorm());  // eq. (5)
      dist[w] = std::sqrt(e2);
      c0 += alpha[w];                                            // eq. (4)
      c += alpha[w] * xi;
      alpha_max = std::max(alpha_max, alpha[w]);
    }
    const double beta = c.dot(n_R) / c0;  // eq. (3), ‖n̂‖ = 1
    const double t_star = beta - test.dot(n_R);
    proj = test + t_star * n_R;  // eq. (1)
    const double alpha_mean = c0 / static_cast<double>(working.size());
    const double jd = static_cast<double>(j);
    const double alpha_lim = j < 9 ? alpha_mean + (alpha_max - alpha_mean) / (10.0 - jd)  // eq. (6)
                                   : alpha_mean + (alpha_max - alpha_mean) / 2.0;
    // Algorithm 1's ε from the cloud's noise σ: a step within the standard error of the working
    // set's mean, σ/√|C_k|, cannot be told from noise, and cutting further only averages fewer
    // points. tolerance_m is a floor, as for fit.
    const double eps = std::max(prm.tolerance_m, ctx.scale.noise_m / std::sqrt(static_cast<double>(working.size())));
    if (trace) {
      DirectedProjectionTrace::Iteration it;
      it.p_W_test = R_RW.transpose() * test;
      it.p_W_proj = R_RW.transpose() * proj;
      it.working_points = static_cast<int>(working.size());
      it.alpha_mean = alpha_mean;
      it.alpha_max = alpha_max;
      it.alpha_lim = alpha_lim;
      it.distance_limit_m = std::numeric_limits<double>::infinity();
      it.epsilon_m = eps;
      trace->iterations.push_back(it);
    }
    if ((proj - test).norm() <= eps || alpha_max == 1.0) {
      converged = true;
      if (trace) trace->iterations.back().last = true;
      break;
    }
    // Back-side rejection (Sec. III-A). The paper gives no formula; we mirror eq. (6) on the
    // distances to the test point, so only the furthest points go early and the cut tightens.
    double d_lim = std::numeric_limits<double>::infinity();
    if (!full_cloud) {
      const double d_mean = std::accumulate(dist.begin(), dist.end(), 0.0) / static_cast<double>(dist.size());
      const double d_max = *std::max_element(dist.begin(), dist.end());
      d_lim = j < 9 ? d_max - (d_max - d_mean) / (10.0 - jd) : d_mean + (d_max - d_mean) / 2.0;
    }
    std::vector<int> kept;
    kept.reserve(working.size());
    for (std::size_t w = 0; w < working.size(); ++w) {
      if (alpha[w] >= alpha_lim && dist[w] <= d_lim) kept.push_back(working[w]);
    }
    if (trace) trace->iterations.back().distance_limit_m = d_lim;
    // Never cut below min_points: eq. (6) alone keeps the highest weight but goes on halving
    // the set down to one noisy point, and ANDed with the distance cut it can keep nothing (the
    // highest weight may be among the furthest points). The set then is final, and so is its
    // footpoint: with the same set the next eq. (3) would return the same mean (eq. (5)'s
    // weights are ≈ 1 at these scales, see the header).
    if (kept.size() < static_cast<std::size_t>(prm.min_points)) {
      converged = true;
      if (trace) trace->iterations.back().last = true;
      break;
    }
    if (trace) record_cuts(alpha, dist, alpha_lim, d_lim, j, slot, kept_slot, *trace);
    working.swap(kept);
    test = proj;
  }
  fp.iterations = j;
  fp.points_used = static_cast<int>(working.size());
  if (!converged) {
    fp.status = working.empty() ? FootpointStatus::too_few_points : FootpointStatus::no_convergence;
    return fp;
  }
  // The iteration converges wherever the ray is, even in empty space beside the cloud (it
  // keeps the points nearest the ray): a footpoint with no cloud point near it is a miss.
  std::vector<int> near;
  ctx.index.ball(proj, prm.cylinder_radius_m, near);
  if (near.size() < 3) {
    fp.status = FootpointStatus::miss;
    return fp;
  }
  const Eigen::Vector3d normal = tangent_plane_normal(ctx, proj, prm.normal_neighbours);
  if (!normal.allFinite()) {
    fp.status = FootpointStatus::too_few_points;
    return fp;
  }
  if (std::abs(normal.z()) < std::cos(prm.max_incidence_deg * std::numbers::pi / 180.0)) {
    fp.status = FootpointStatus::grazing;
    return fp;
  }
  fp.status = FootpointStatus::ok;
  fp.p_WF = proj;  // ray frame here; the caller maps it to the world
  fp.n_WF = normal;
  fp.ray_parameter = proj.z() - q_S.z();
  return fp;
}

}  // namespace vbic::planning::detail
