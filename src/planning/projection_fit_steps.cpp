// The default projection's local geometry and checks (projection_fit_steps.hpp).
#include "projection_fit_steps.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace vbic::planning::detail::fit {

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

Plane fit_plane(const std::vector<Eigen::Vector3d>& P, const std::vector<int>& ids) {
  // One pass, in coordinates relative to the first point (no cancellation far from the origin).
  const Eigen::Vector3d o = P[static_cast<std::size_t>(ids.front())];
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (int i : ids) {
    const Eigen::Vector3d d = P[static_cast<std::size_t>(i)] - o;
    s += d;
    S.noalias() += d * d.transpose();
  }
  const double count = static_cast<double>(ids.size());
  const Eigen::Matrix3d C = S - s * s.transpose() / count;
  // The closed form suits a start plane: the smallest eigenvalue of a sheet is well apart.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(C);
  Eigen::Vector3d n = eig.eigenvectors().col(0);
  if (n.z() > 0) n = -n;
  return {o + s / count, n};
}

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

Support check_support(const std::vector<Eigen::Vector2d>& xy, double radius) {
  if (xy.size() < 8) return Support::hole;
  const double density = static_cast<double>(xy.size()) / (std::numbers::pi * radius * radius);
  // Edge: some 150° wedge around the crossing (five consecutive 30° sectors) holds less than
  // a quarter of its share. Counted over the whole wedge, not sector by sector, so a few
  // points scattered past the edge (noise, strays) cannot break it up.
  constexpr int kSectors = 12;
  constexpr int kWedge = 5;
  const double ring = std::min(radius, 6.0 / std::sqrt(density));
  int count[kSectors] = {};
  // Hole: the third-nearest point is far beyond where a sampled surface would put it (with
  // Poisson sampling, fewer than 3 points in a disc holding 27 on average: p < 1e-8).
  double nearest[3] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                       std::numeric_limits<double>::infinity()};
  for (const auto& p : xy) {
    const double n = p.norm();
    if (n < nearest[2]) {
      nearest[2] = n;
      if (nearest[2] < nearest[1]) std::swap(nearest[1], nearest[2]);
      if (nearest[1] < nearest[0]) std::swap(nearest[0], nearest[1]);
    }
    if (n > ring || n < 1e-12) continue;
    const double a = std::atan2(p.y(), p.x()) + std::numbers::pi;
    count[std::min(kSectors - 1, static_cast<int>(a / (2.0 * std::numbers::pi) * kSectors))]++;
  }
  if (nearest[2] > 3.0 * std::sqrt(3.0 / (std::numbers::pi * density))) return Support::hole;
  const double expected = density * std::numbers::pi * ring * ring / kSectors;
  for (int first = 0; first < kSectors; ++first) {
    int wedge = 0;
    for (int k = first; k < first + kWedge; ++k) wedge += count[k % kSectors];
    if (wedge < 0.25 * kWedge * expected) return Support::edge;
  }
  return Support::ok;
}

double ball_sample(const ProjectionContext& ctx, const Eigen::Vector3d& q, double r, std::size_t cap,
                   std::vector<int>& nb) {
  const double kept = ctx.index.ball_sample(q, r, cap, nb);
  if (ctx.clip) {
    const auto& P = ctx.index.points();
    const FarSheetClip& c = *ctx.clip;
    nb.erase(std::remove_if(nb.begin(), nb.end(),
                            [&](int i) { return c.normal.dot(P[static_cast<std::size_t>(i)]) > c.offset; }),
             nb.end());
  }
  return kept;
}

double curvature_radius_limit(const SurfaceLayer& layer, double r) {
  const Eigen::Matrix<double, 6, 1>& c = layer.coeffs;
  Eigen::Matrix2d H;
  H << 2.0 * c[3], c[4], c[4], 2.0 * c[5];
  const double kappa = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(H).eigenvalues().cwiseAbs().maxCoeff() / (r * r);
  return 0.35 / std::max(kappa, 1e-9);
}

double largest_local_radius(const ProjectionContext& ctx) {
  return std::min(30.0 * ctx.scale.median_spacing_m, 0.1 * ctx.scale.extent_m);
}

RadiusLimits radius_limits(const ProjectionContext& ctx, double density) {
  const double spacing = ctx.scale.median_spacing_m;
  RadiusLimits lim;
  lim.min = 2.0 * spacing;
  lim.cap = largest_local_radius(ctx);
  lim.points = std::sqrt(static_cast<double>(ctx.params.neighbourhood_points) / (std::numbers::pi * density));
  return lim;
}

double radius_for_normal_noise(double sigma, double lambda, double target_deg) {
  const double theta = target_deg * kDeg;
  const double r = std::sqrt(2.0 * sigma / (theta * std::sqrt(std::numbers::pi * lambda)));
  if (std::numbers::pi * lambda * r * r > static_cast<double>(kMaxNeighbourhood)) {
    return 2.0 * sigma / (theta * std::sqrt(static_cast<double>(kMaxNeighbourhood)));
  }
  return r;
}

bool is_surface_sheet(const ProjectionContext& ctx, const SurfaceLayer& layer, const std::vector<Eigen::Vector3d>& local,
                      double r, double thinning) {
  double wsum = 0;
  Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
  for (std::size_t k = 0; k < local.size(); ++k) {
    const double w = layer.responsibility[k];
    wsum += w;
    S += w * local[k].head<2>() * local[k].head<2>().transpose();
  }
  if (wsum < ctx.params.min_points) return false;
  const double spacing = ctx.scale.median_spacing_m;
  if (wsum * thinning < std::numbers::pi * r * r / (16.0 * spacing * spacing)) return false;
  S /= wsum;
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(S).eigenvalues()[0] >= 0.015 * r * r;
}

bool extends_beyond(const ProjectionContext& ctx, const SurfaceLayer& layer, const Eigen::Matrix3d& F,
                    const Eigen::Vector3d& p0, double r) {
  std::vector<int> nb;
  // The ball reaches past the ring so that a sheet curving away inside it is still counted.
  (void)ball_sample(ctx, p0, 1.6 * r, kMaxNeighbourhood, nb);
  const auto& P = ctx.index.points();
  const double band = 2.5 * layer.sigma;
  int inside = 0, ring = 0;
  for (int i : nb) {
    const Eigen::Vector3d l = F.transpose() * (P[static_cast<std::size_t>(i)] - p0);
    if (std::abs(l.z() - layer.height(l.x(), l.y(), r)) > band) continue;
    const double rho2 = l.head<2>().squaredNorm();
    if (rho2 <= r * r) {
      ++inside;
    } else if (rho2 <= 2.0 * r * r) {
      ++ring;
    }
  }
  return inside < 20 || ring >= 0.4 * inside;
}

double responsibility_sum(const SurfaceLayer& layer) {
  double sum = 0;
  for (double w : layer.responsibility) sum += w;
  return sum;
}

std::optional<Eigen::Vector3d> robust_plane_normal(const std::vector<Eigen::Vector3d>& P, const std::vector<int>& ids,
                                                   double band) {
  const std::size_t n = ids.size();
  if (n < 20 || !(band > 0)) return std::nullopt;
  const auto at = [&](std::size_t k) -> const Eigen::Vector3d& { return P[static_cast<std::size_t>(ids[k])]; };
  std::uint64_t state = 0x9E3779B97F4A7C15ull ^ n;
  const auto next = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<std::size_t>((state >> 33) % n);
  };
  const std::size_t stride = (n + 199) / 200;
  double best_score = 0;
  Eigen::Vector3d best_n = Eigen::Vector3d::Zero(), best_o = Eigen::Vector3d::Zero();
  for (int trial = 0; trial < 48; ++trial) {
    const Eigen::Vector3d& a = at(next());
    const Eigen::Vector3d nrm = (at(next()) - a).cross(at(next()) - a);
    if (nrm.norm() < 1e-12) continue;
    const Eigen::Vector3d u = nrm.normalized();
    double score = 0;
    for (std::size_t k = 0; k < n; k += stride) {  // scored on about 200 points, as the mixture's start
      const double e = (at(k) - a).dot(u) / band;
      if (e * e < 1.0) score += 1.0 - e * e;
    }
    if (score > best_score) {
      best_score = score;
      best_n = u;
      best_o = a;
    }
  }
  std::vector<int> inliers;
  for (std::size_t k = 0; k < n; ++k) {
    if (std::abs((at(k) - best_o).dot(best_n)) < band) inliers.push_back(ids[k]);
  }
  if (inliers.size() < 20) return std::nullopt;
  const Eigen::Vector3d normal = fit_plane(P, inliers).normal;
  if (std::abs(normal.z()) <= 0.1) return std::nullopt;
  return normal;
}

void start_from_plane(const Plane& start, const Eigen::Vector3d& q_S, Eigen::Vector3d& m, double& t) {
  m = start.normal;
  t = std::abs(m.z()) > 0.1 ? (start.centroid - q_S).dot(m) / m.z() : start.centroid.z() - q_S.z();
  if (std::abs(m.z()) <= 0.1) m = -Eigen::Vector3d::UnitZ();
  // A plane tilted steeply by a cluster in the run can cross the ray far from any of the
  // run's points, where the first neighbourhood would be empty: start within the run.
  t = std::clamp(t, start.z_first - q_S.z(), start.z_last - q_S.z());
}

void finish_footpoint(const ProjectionContext& ctx, const Eigen::Vector3d& q_S, double t, const Eigen::Vector3d& m,
                      const std::vector<int>& nb, const SurfaceLayer& layer, double r, Footpoint& fp) {
  const auto& P = ctx.index.points();
  const Eigen::Vector3d f_R = q_S + t * Eigen::Vector3d::UnitZ();
  const Eigen::Matrix3d T = frame_from_normal(m);
  std::vector<Eigen::Vector2d> xy;
  xy.reserve(nb.size());
  for (std::size_t k = 0; k < nb.size(); ++k) {
    if (layer.responsibility[k] <= 0.5) continue;
    const Eigen::Vector3d d = T.transpose() * (P[static_cast<std::size_t>(nb[k])] - f_R);
    xy.emplace_back(d.x(), d.y());
  }
  fp.points_used = static_cast<int>(xy.size());
  switch (check_support(xy, r)) {
    case Support::hole: fp.status = FootpointStatus::hole; return;
    case Support::edge: fp.status = FootpointStatus::edge; return;
    case Support::ok: break;
  }
  fp.status = FootpointStatus::ok;
  fp.p_WF = f_R;  // ray frame; the caller maps it to the world
  fp.n_WF = m;
  fp.ray_parameter = t;
  // The slope of a least-squares fit over a disc: σ² / Σx² = σ² / (n r² / 4) per axis.
  fp.normal_sigma_rad = 2.0 * layer.sigma_across(r) / (r * std::sqrt(static_cast<double>(xy.size())));
  // The normal from local jets around the footpoint (local_jet.hpp): the fit's radius was
  // chosen to find the sheet and its crossing; the normal's own radius and order are chosen
  // from its bias and noise, up to the largest neighbourhood a local fit may use.
  std::vector<int> sheet;  // the points the fit holds, by position in the index
  for (std::size_t k = 0; k < nb.size(); ++k) {
    if (layer.responsibility[k] > 0.5) sheet.push_back(nb[k]);
  }
  std::sort(sheet.begin(), sheet.end());
  std::vector<int> around;
  const double r_max = std::max(r, largest_local_radius(ctx));
  (void)ball_sample(ctx, f_R, r_max, kJetNeighbourhood, around);
  std::vector<Eigen::Vector3d> local(around.size());
  std::vector<char> on_sheet(around.size());
  for (std::size_t k = 0; k < around.size(); ++k) {
    local[k] = T.transpose() * (P[static_cast<std::size_t>(around[k])] - f_R);
    on_sheet[k] = std::binary_search(sheet.begin(), sheet.end(), around[k]) ? 1 : 0;
  }
  JetNormalOptions options;
  options.start_radius = r;
  options.max_radius = r_max;
  options.noise_sigma = layer.sigma_across(r);
  const JetNormal jet = estimate_jet_normal(local, on_sheet, options);
  if (!jet.valid) return;
  Eigen::Vector3d n = T * jet.normal();
  if (n.z() > 0) n = -n;
  if (std::abs(n.z()) < std::cos(ctx.params.max_incidence_deg * kDeg)) return;
  fp.n_WF = n;
  fp.normal_sigma_rad = jet.sigma_rad();
}

void to_local(const std::vector<Eigen::Vector3d>& P, const std::vector<int>& nb, const Eigen::Matrix3d& F,
              const Eigen::Vector3d& p0, std::vector<Eigen::Vector3d>& local) {
  local.resize(nb.size());
  for (std::size_t k = 0; k < nb.size(); ++k) local[k] = F.transpose() * (P[static_cast<std::size_t>(nb[k])] - p0);
}

bool fills_the_disc(const std::vector<Eigen::Vector3d>& local, const SurfaceLayer& layer, const Eigen::Vector2d& c,
                    double r) {
  int count[16] = {};
  int total = 0;
  for (std::size_t k = 0; k < local.size(); ++k) {
    if (layer.responsibility[k] <= 0.5) continue;
    const Eigen::Vector2d p = local[k].head<2>() - c;
    const double x = p.x(), y = p.y();
    // Octant from signs and the larger coordinate, without a trigonometric call.
    const int octant = (x < 0 ? 4 : 0) + (y < 0 ? 2 : 0) + (std::abs(x) < std::abs(y) ? 1 : 0);
    ++count[octant + (p.squaredNorm() > 0.5 * r * r ? 8 : 0)];
    ++total;
  }
  // 3.3 standard deviations below the mean count: all 16 of a sampled disc's cells pass 98
  // times in 100; a cell left empty by an edge or a hole fails once the disc holds 200 points.
  const double mean = static_cast<double>(total) / 16.0;
  const double least = std::max(1.0, mean - 3.3 * std::sqrt(mean));
  return std::all_of(std::begin(count), std::end(count), [&](int n) { return static_cast<double>(n) >= least; });
}

}  // namespace vbic::planning::detail::fit
