// The default projection: selection cylinder, first surface layer along the ray, robust local
// quadric fit intersected with the ray (the footpoint stays on its ray, eq. (1)).
#include "layered_surface_fit.hpp"
#include "projection_methods.hpp"

#include <Eigen/Geometry>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <cstdint>

namespace vbic::planning::detail {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Orthonormal frame with z = m (columns x, y, z), expressed in the ray frame.
Eigen::Matrix3d frame_from_normal(const Eigen::Vector3d& m) {
  Eigen::Index axis = 0;
  m.cwiseAbs().minCoeff(&axis);
  const Eigen::Vector3d x = m.cross(Eigen::Vector3d::Unit(axis)).normalized();
  Eigen::Matrix3d F;
  F.col(0) = x;
  F.col(1) = m.cross(x);
  F.col(2) = m;
  return F;
}

// Least-squares plane of a set of points: centroid and unit normal facing -z (the viewer).
struct Plane {
  Eigen::Vector3d centroid;
  Eigen::Vector3d normal;
};
Plane fit_plane(const std::vector<Eigen::Vector3d>& P, const std::vector<int>& ids) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i : ids) c += P[static_cast<std::size_t>(i)];
  c /= static_cast<double>(ids.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int i : ids) {
    const Eigen::Vector3d d = P[static_cast<std::size_t>(i)] - c;
    C += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
  Eigen::Vector3d n = eig.eigenvectors().col(0);
  if (n.z() > 0) n = -n;
  return {c, n};
}

// Crossing of the ray τ d_L (through the local origin) with the layer; nullopt if none.
std::optional<double> ray_crossing(const SurfaceLayer& layer, const Eigen::Vector3d& d, double r) {
  const Eigen::Matrix<double, 6, 1>& c = layer.coeffs;
  const double A = (c[3] * d.x() * d.x() + c[4] * d.x() * d.y() + c[5] * d.y() * d.y()) / (r * r);
  const double B = (c[1] * d.x() + c[2] * d.y()) / r - d.z();
  const double C = c[0];
  if (std::abs(A) * std::abs(C) < 1e-12 * B * B) {  // effectively linear
    if (std::abs(B) < 1e-15) return std::nullopt;
    return -C / B;
  }
  const double disc = B * B - 4.0 * A * C;
  if (disc < 0) return std::nullopt;
  // The root nearest the local origin, computed without cancellation.
  const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
  const double t1 = q / A;
  const double t2 = std::abs(q) > 0 ? C / q : t1;
  return std::abs(t1) < std::abs(t2) ? t1 : t2;
}

enum class Support { ok, hole, edge };

// Is the crossing surrounded by the layer's points? A hole leaves an empty disc around it; an
// edge leaves a wide empty sector. Both tests use the layer's own density and count several
// points, so a stray outlier near the crossing cannot make a hole or an edge look sampled.
Support check_support(const std::vector<Eigen::Vector2d>& xy, double radius) {
  if (xy.size() < 8) return Support::hole;
  const double density = static_cast<double>(xy.size()) / (std::numbers::pi * radius * radius);
  // Hole: the third-nearest point is far beyond where a sampled surface would put it (with
  // Poisson sampling, fewer than 3 points in a disc holding 27 on average: p < 1e-8).
  std::vector<double> d(xy.size());
  for (std::size_t i = 0; i < xy.size(); ++i) d[i] = xy[i].norm();
  std::nth_element(d.begin(), d.begin() + 2, d.end());
  if (d[2] > 3.0 * std::sqrt(3.0 / (std::numbers::pi * density))) return Support::hole;
  // Edge: a run of near-empty 30° sectors spanning 150° or more around the crossing.
  constexpr int kSectors = 12;
  const double ring = std::min(radius, 6.0 / std::sqrt(density));
  int count[kSectors] = {};
  for (const auto& p : xy) {
    const double n = p.norm();
    if (n > ring || n < 1e-12) continue;
    const double a = std::atan2(p.y(), p.x()) + std::numbers::pi;
    count[std::min(kSectors - 1, static_cast<int>(a / (2.0 * std::numbers::pi) * kSectors))]++;
  }
  const double expected = density * std::numbers::pi * ring * ring / kSectors;
  int run = 0, longest = 0;
  for (int k = 0; k < 2 * kSectors; ++k) {
    run = count[k % kSectors] < 0.25 * expected ? run + 1 : 0;
    longest = std::max(longest, run);
  }
  return longest >= 5 ? Support::edge : Support::ok;
}

// Neighbourhoods larger than this are thinned: the normal's precision is then held by a
// larger radius instead (see the radius rule below), and the cost per footpoint stays flat
// however dense the cloud.
constexpr std::size_t kMaxNeighbourhood = 800;

// Keeps about `cap` of the indices, chosen by a hash of the cloud index: deterministic, the
// same point kept or dropped whichever neighbourhood it appears in, and blind to the order
// of the cloud.
void thin_out(std::vector<int>& ids, std::size_t cap) {
  if (ids.size() <= cap) return;
  const auto threshold = static_cast<std::uint64_t>(static_cast<double>(cap) / static_cast<double>(ids.size()) * 4294967296.0);
  ids.erase(std::remove_if(ids.begin(), ids.end(),
                           [&](int i) {
                             const std::uint64_t h = (static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ull) >> 32;
                             return h >= threshold;
                           }),
            ids.end());
}

// The largest neighbourhood radius a quadric height field is trusted over: well inside the
// radius of curvature the fit measured.
double curvature_radius_limit(const SurfaceLayer& layer, double r) {
  const Eigen::Matrix<double, 6, 1>& c = layer.coeffs;
  Eigen::Matrix2d H;
  H << 2.0 * c[3], c[4], c[4], 2.0 * c[5];
  const double kappa = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(H).eigenvalues().cwiseAbs().maxCoeff() / (r * r);
  return 0.35 / std::max(kappa, 1e-9);
}

struct Attempt {
  Footpoint footpoint;
  bool surface_found = false;  // false: this cluster is not a surface; try the next one
};

// Refines a footpoint from the plane of one t-cluster of the selection cylinder.
Attempt refine(const ProjectionContext& ctx, const Eigen::Vector3d& q_S, const Plane& start, double density) {
  const auto& P = ctx.index.points();
  const ProjectionParams& prm = ctx.params;
  const double cos_max = std::cos(prm.max_incidence_deg * kDeg);
  const double spacing = ctx.scale.median_spacing_m;
  // A local fit stays local: at most 30 spacings, and a tenth of the cloud's extent (a
  // sparse cloud's spacing would otherwise let one neighbourhood span the whole object).
  const double r_cap = std::min(30.0 * spacing, 0.1 * ctx.scale.extent_m);
  const double r_points = std::sqrt(static_cast<double>(prm.neighbourhood_points) / (std::numbers::pi * density));

  Attempt out;
  Footpoint& fp = out.footpoint;
  // The start plane of a small cluster can be far off; the fits below correct it. Only a
  // plane nearly along the ray is useless as a start: begin at the cluster's centroid then.
  Eigen::Vector3d m = start.normal;
  double t = std::abs(m.z()) > 0.1 ? (start.centroid - q_S).dot(m) / m.z() : start.centroid.z() - q_S.z();
  if (std::abs(m.z()) <= 0.1) m = -Eigen::Vector3d::UnitZ();
  double r = std::clamp(r_points, 2.0 * spacing, r_cap);
  bool radius_settled = false;
  bool curvature_checked = false;
  int layer_growths = 0;
  std::vector<int> nb;
  std::vector<Eigen::Vector3d> local;
  LayeredFit fit;
  const SurfaceLayer* layer = nullptr;
  Eigen::Matrix3d F;
  double tau = 0;
  bool converged = false;
  int it = 0;
  for (; it < prm.max_iterations; ++it) {
    const Eigen::Vector3d p0 = q_S + t * Eigen::Vector3d::UnitZ();
    ctx.index.ball(p0, r, nb);
    const double thinning = static_cast<double>(nb.size());
    thin_out(nb, kMaxNeighbourhood);
    const double kept = static_cast<double>(std::max<std::size_t>(nb.size(), 1));
    if (static_cast<int>(nb.size()) < prm.min_points) {
      fp.status = FootpointStatus::too_few_points;
      out.surface_found = true;
      return out;
    }
    F = frame_from_normal(m);
    local.resize(nb.size());
    for (std::size_t k = 0; k < nb.size(); ++k) local[k] = F.transpose() * (P[static_cast<std::size_t>(nb[k])] - p0);
    LayeredFitOptions fit_options;
    fit_options.prior_sigma = ctx.scale.noise_m;
    fit = fit_layers(local, r, fit_options);
    layer = nullptr;  // it pointed into the previous fit
    if (!fit.valid) {
      fp.status = FootpointStatus::too_few_points;
      out.surface_found = true;
      return out;
    }
    if (fit.ambiguous && fit.layers.size() == 1 && layer_growths < 2) {
      // One sheet or two? Twice the radius brings four times the evidence.
      const double r_grown = std::min(2.0 * r, r_cap);
      if (r_grown > 1.2 * r) {
        ++layer_growths;
        radius_settled = curvature_checked = true;  // the growth already respected both
        r = r_grown;
        continue;
      }
    }
    const Eigen::Vector3d d_L = F.transpose() * Eigen::Vector3d::UnitZ();
    // First layer along the ray that is a surface: thin against the ball and spread across it.
    layer = nullptr;
    std::optional<double> best;
    bool grazing_seen = false;
    // A sheet much thicker than the cloud's noise is a cluster of outliers, not a surface.
    const double max_sigma = std::min(0.2 * r, 3.0 * ctx.scale.noise_m + 0.1 * spacing);
    for (const auto& l : fit.layers) {
      if (l.sigma > max_sigma) continue;
      double wsum = 0;
      Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
      for (std::size_t k = 0; k < local.size(); ++k) {
        const double w = l.responsibility[k];
        wsum += w;
        S += w * local[k].head<2>() * local[k].head<2>().transpose();
      }
      if (wsum < prm.min_points) continue;
      // A surface is sampled about as densely as the cloud is: a sheet far sparser than
      // the cloud's typical spacing is a chance alignment of strays, not a surface.
      if (wsum * thinning / kept < std::numbers::pi * r * r / (16.0 * spacing * spacing)) continue;
      S /= wsum;
      // A uniform disc has variance r²/4 per axis; half a disc (an edge) still passes.
      if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(S).eigenvalues()[0] < 0.015 * r * r) continue;
      const Eigen::Vector2d g0 = l.gradient(0.0, 0.0, r);
      if (std::abs((F * Eigen::Vector3d(-g0.x(), -g0.y(), 1.0)).normalized().z()) < cos_max) {
        grazing_seen = true;  // a surface, but seen edge-on
        continue;
      }
      const auto crossing = ray_crossing(l, d_L, r);
      if (!crossing) {
        grazing_seen = true;  // the ray passes beside a curved sheet it nearly touches
        continue;
      }
      if (!best || *crossing < *best) {
        best = crossing;
        layer = &l;
      }
    }
    if (!layer && grazing_seen) {
      fp.status = FootpointStatus::grazing;
      out.surface_found = true;
      return out;
    }
    if (!layer) {
      // Nothing surface-like yet: the neighbourhood may be too small for the noise, or a
      // cluster of outliers may fill it. A larger one shows the surface behind either.
      if (r >= r_cap) return out;  // not a surface here
      r = std::min(2.0 * r, r_cap);
      continue;
    }
    out.surface_found = true;
    tau = *best;
    t += tau;
    const Eigen::Vector3d x_L = tau * d_L;
    const Eigen::Vector2d g = layer->gradient(x_L.x(), x_L.y(), r);
    m = (F * Eigen::Vector3d(-g.x(), -g.y(), 1.0)).normalized();
    if (m.z() > 0) m = -m;
    if (std::abs(m.z()) < cos_max) {
      fp.status = FootpointStatus::grazing;
      return out;
    }
    if (!radius_settled) {
      // Grow the neighbourhood until the normal's noise meets the target: a plane fit's
      // slope has std 2σ / (r² √(πλ)) over a disc of density λ. Then, with the curvature
      // now measured over the larger disc, stay well inside the curvature radius so the
      // quadric height field holds.
      radius_settled = true;
      double inliers = 0;
      for (double w : layer->responsibility) inliers += w;
      const double lambda = std::max(inliers, 1.0) / (std::numbers::pi * r * r) * (thinning / kept);
      const double theta = prm.target_normal_noise_deg * kDeg;
      double r_noise = std::sqrt(2.0 * layer->sigma / (theta * std::sqrt(std::numbers::pi * lambda)));
      // Past the thinning cap the count stops growing with r: std = 2σ / (r √cap).
      if (std::numbers::pi * lambda * r_noise * r_noise > static_cast<double>(kMaxNeighbourhood)) {
        r_noise = 2.0 * layer->sigma / (theta * std::sqrt(static_cast<double>(kMaxNeighbourhood)));
      }
      const double r_new = std::clamp(std::max(r_points, r_noise), 2.0 * spacing, r_cap);
      if (r_new > 1.15 * r || r_new < 0.85 * r) {
        r = r_new;
        continue;
      }
    } else if (!curvature_checked) {
      curvature_checked = true;
      const double r_curv = curvature_radius_limit(*layer, r);
      if (r > 1.15 * r_curv) {
        r = std::max(r_curv, std::min(r_points, r));
        continue;
      }
    }
    // Settled once recentring moves the crossing by less than half its standard error.
    double inliers = 0;
    for (double w : layer->responsibility) inliers += w;
    if (std::abs(tau) <= std::max(prm.tolerance_m, 0.5 * layer->sigma / std::sqrt(std::max(inliers, 1.0)))) {
      converged = true;
      break;
    }
  }
  fp.iterations = it + 1;
  // Still moving after the cap, but by little against the neighbourhood: the crossing lies
  // well inside the fitted patch, where the fit holds; accept it.
  if (!converged && layer && std::abs(tau) < 0.05 * r) converged = true;
  if (!converged) {
    fp.status = FootpointStatus::no_convergence;
    return out;
  }
  // Support of the crossing, in the tangent plane at the footpoint.
  const Eigen::Vector3d f_R = q_S + t * Eigen::Vector3d::UnitZ();
  const Eigen::Matrix3d T = frame_from_normal(m);
  std::vector<Eigen::Vector2d> xy;
  double used = 0;
  for (std::size_t k = 0; k < nb.size(); ++k) {
    if (layer->responsibility[k] <= 0.5) continue;
    used += 1;
    const Eigen::Vector3d d = T.transpose() * (P[static_cast<std::size_t>(nb[k])] - f_R);
    xy.emplace_back(d.x(), d.y());
  }
  fp.points_used = static_cast<int>(used);
  switch (check_support(xy, r)) {
    case Support::hole: fp.status = FootpointStatus::hole; return out;
    case Support::edge: fp.status = FootpointStatus::edge; return out;
    case Support::ok: break;
  }
  fp.status = FootpointStatus::ok;
  fp.p_WF = f_R;  // ray frame; the caller maps it to the world
  fp.n_WF = m;
  fp.ray_parameter = t;
  return out;
}

}  // namespace

Footpoint project_fit(const ProjectionContext& ctx, const Eigen::Vector3d& q_S) {
  const auto& P = ctx.index.points();
  const ProjectionParams& prm = ctx.params;
  const double rho = prm.cylinder_radius_m;
  const double t_min = q_S.z() - prm.behind_plane_m;
  std::vector<int> cand;
  double R = rho;
  for (;;) {
    ctx.index.cylinder(q_S.x(), q_S.y(), R, cand);
    cand.erase(std::remove_if(cand.begin(), cand.end(), [&](int i) { return P[static_cast<std::size_t>(i)].z() < t_min; }),
               cand.end());
    if (static_cast<int>(cand.size()) >= prm.min_points || R >= 8.0 * rho) break;
    R *= 2.0;
  }
  Footpoint fp;
  if (cand.empty()) {
    fp.status = FootpointStatus::miss;
    return fp;
  }
  if (static_cast<int>(cand.size()) < prm.min_points) {  // a few strays, no surface
    fp.status = FootpointStatus::miss;
    return fp;
  }
  std::stable_sort(cand.begin(), cand.end(),
                   [&](int a, int b) { return P[static_cast<std::size_t>(a)].z() < P[static_cast<std::size_t>(b)].z(); });
  // Layers along the ray: runs of points with no gap wider than the cylinder radius, tried in
  // order along the ray. A run that is not a surface (stray outliers, a cluster of them) is
  // rejected by the local fit, and the next one is tried; a sparse front surface is not
  // skipped for being small.
  std::size_t begin = 0;
  int tried = 0;
  while (begin < cand.size() && tried < 6) {
    std::size_t end = begin + 1;
    while (end < cand.size() &&
           P[static_cast<std::size_t>(cand[end])].z() - P[static_cast<std::size_t>(cand[end - 1])].z() <= R) {
      ++end;
    }
    if (end - begin >= 3) {
      ++tried;
      const std::vector<int> run(cand.begin() + static_cast<std::ptrdiff_t>(begin), cand.begin() + static_cast<std::ptrdiff_t>(end));
      const Plane plane = fit_plane(P, run);
      const double density = static_cast<double>(run.size()) * std::max(std::abs(plane.normal.z()), 0.1) /
                             (std::numbers::pi * R * R);
      // A sheet crossed at incidence φ fills the cylinder over a length 2ρ tan φ along the
      // ray; a run far longer than that at the largest incidence allowed means the ray grazes.
      if (static_cast<int>(run.size()) >= prm.min_points) {
        const double t5 = P[static_cast<std::size_t>(run[run.size() / 20])].z();
        const double t95 = P[static_cast<std::size_t>(run[run.size() - 1 - run.size() / 20])].z();
        if (t95 - t5 > 0.9 * 2.0 * R * std::tan(prm.max_incidence_deg * kDeg)) {
          fp.status = FootpointStatus::grazing;
          return fp;
        }
      }
      Attempt a = refine(ctx, q_S, plane, density);
      if (a.surface_found) return a.footpoint;
    }
    begin = end;
  }
  fp.status = FootpointStatus::miss;
  return fp;
}

}  // namespace vbic::planning::detail
