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

Footpoint project_dp(const ProjectionContext& ctx, const Eigen::Vector3d& q_S, bool full_cloud) {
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
    if ((proj - test).norm() <= eps || alpha_max == 1.0) {
      converged = true;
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
    // Never cut below min_points: eq. (6) alone keeps the highest weight but goes on halving
    // the set down to one noisy point, and ANDed with the distance cut it can keep nothing (the
    // highest weight may be among the furthest points). The set then is final, and so is its
    // footpoint: with the same set the next eq. (3) would return the same mean (eq. (5)'s
    // weights are ≈ 1 at these scales, see the header).
    if (kept.size() < static_cast<std::size_t>(prm.min_points)) {
      converged = true;
      break;
    }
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
