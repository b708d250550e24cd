// The default projection: selection cylinder, first surface layer along the ray, local quadric
// fit intersected with the ray (the footpoint stays on its ray, eq. (1)). Each layer is tried
// first as a clean single sheet (a trimmed least-squares quadric with a residual test, tens of
// microseconds), and only when that test fails with the robust mixture fit.
#include "layered_surface_fit.hpp"
#include "local_jet.hpp"
#include "projection_methods.hpp"

#include <Eigen/Geometry>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <cstdio>
#include <cstdlib>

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
  // Where along the ray the points it was fitted to lie (ray-frame z), if known.
  double z_first = -std::numeric_limits<double>::infinity();
  double z_last = std::numeric_limits<double>::infinity();
};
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

// Neighbourhoods larger than this are subsampled (RayFrameIndex::ball_sample): the normal's
// precision is then held by a larger radius instead (see the radius rule below), and the cost
// per footpoint stays flat however dense the cloud.
constexpr std::size_t kMaxNeighbourhood = 800;

// RayFrameIndex::ball_sample without the points behind the front sheet, if a far twin was
// found along the ray; returns the fraction of the ball sampled.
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

// The largest neighbourhood radius a quadric height field is trusted over: well inside the
// radius of curvature the fit measured.
double curvature_radius_limit(const SurfaceLayer& layer, double r) {
  const Eigen::Matrix<double, 6, 1>& c = layer.coeffs;
  Eigen::Matrix2d H;
  H << 2.0 * c[3], c[4], c[4], 2.0 * c[5];
  const double kappa = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(H).eigenvalues().cwiseAbs().maxCoeff() / (r * r);
  return 0.35 / std::max(kappa, 1e-9);
}

// The largest neighbourhood a local fit may use: 30 point spacings, and a tenth of the
// cloud's extent (a sparse cloud's spacing would otherwise let one neighbourhood span the
// whole object).
double largest_local_radius(const ProjectionContext& ctx) {
  return std::min(30.0 * ctx.scale.median_spacing_m, 0.1 * ctx.scale.extent_m);
}

// The normal's jets are fitted on a subsample of at most this many points: enough for the
// cubic terms over the largest disc, at a cost linear in it.
constexpr std::size_t kJetNeighbourhood = 4000;

struct Attempt {
  Footpoint footpoint;
  bool surface_found = false;  // false: this cluster is not a surface; try the next one
};

// Neighbourhood radii of one attempt, from the cloud's scale and the start density (points
// per unit area of the surface).
struct RadiusLimits {
  double min = 0;
  double cap = 0;
  double points = 0;  // holds neighbourhood_points at the start density
};
RadiusLimits radius_limits(const ProjectionContext& ctx, double density) {
  const double spacing = ctx.scale.median_spacing_m;
  RadiusLimits lim;
  lim.min = 2.0 * spacing;
  lim.cap = largest_local_radius(ctx);
  lim.points = std::sqrt(static_cast<double>(ctx.params.neighbourhood_points) / (std::numbers::pi * density));
  return lim;
}

// The radius at which the normal's noise meets the target: a plane fit's slope has std
// 2σ / (r² √(πλ)) over a disc of density λ; past the subsample cap the count stops growing
// with r, and the std is 2σ / (r √cap).
double radius_for_normal_noise(double sigma, double lambda, double target_deg) {
  const double theta = target_deg * kDeg;
  const double r = std::sqrt(2.0 * sigma / (theta * std::sqrt(std::numbers::pi * lambda)));
  if (std::numbers::pi * lambda * r * r > static_cast<double>(kMaxNeighbourhood)) {
    return 2.0 * sigma / (theta * std::sqrt(static_cast<double>(kMaxNeighbourhood)));
  }
  return r;
}

// Is a fitted layer a surface? Thin against the ball (checked by the caller), sampled about
// as densely as the cloud (a far sparser sheet is a chance alignment of strays), and spread
// across the ball (a uniform disc has variance r²/4 per axis; half a disc, an edge, passes).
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

// Does the sheet go on beyond the ball, as a surface does and a cluster of outliers does
// not? The fitted quadric, extended to the ring between r and √2 r around the ball's axis
// (of the same area as the disc inside r), must hold points within its scatter there: a
// surface sampled evenly puts as many there as inside r; at least 40 % of them are asked for
// (an edge or a strip across the ball still passes, a curved surface's quadric still holds
// that close), while a sheet fitted to a compact cluster (whose extension meets nothing, or
// cuts the true surface along a line) has next to none there. Fewer than 20 points inside
// say too little to reject anything.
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

// The normal of the plane that holds the most points of `ids` within ±band (MSAC over planes
// through point triples, drawn deterministically), refined by least squares on those points;
// facing the viewer (-z). A cluster holds fewer points than a surface across a wide enough
// ball; nullopt when no plane holds 20 points or it lies along the ray.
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

// Where an attempt starts: the crossing of the ray with the run's plane, and its normal. The
// start plane of a small run can be far off; the fits correct it. Only a plane nearly along
// the ray is useless as a start: begin at the run's centroid, facing the ray, then.
void start_from_plane(const Plane& start, const Eigen::Vector3d& q_S, Eigen::Vector3d& m, double& t) {
  m = start.normal;
  t = std::abs(m.z()) > 0.1 ? (start.centroid - q_S).dot(m) / m.z() : start.centroid.z() - q_S.z();
  if (std::abs(m.z()) <= 0.1) m = -Eigen::Vector3d::UnitZ();
  // A plane tilted steeply by a cluster in the run can cross the ray far from any of the
  // run's points, where the first neighbourhood would be empty: start within the run.
  t = std::clamp(t, start.z_first - q_S.z(), start.z_last - q_S.z());
}

// The last step of an attempt: is the crossing surrounded by the layer's points (tested in the
// tangent plane at the footpoint)? Sets the footpoint's status, and its point and normal if ok.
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

// The points of `nb` in the local frame F centred at p0.
void to_local(const std::vector<Eigen::Vector3d>& P, const std::vector<int>& nb, const Eigen::Matrix3d& F,
              const Eigen::Vector3d& p0, std::vector<Eigen::Vector3d>& local) {
  local.resize(nb.size());
  for (std::size_t k = 0; k < nb.size(); ++k) local[k] = F.transpose() * (P[static_cast<std::size_t>(nb[k])] - p0);
}

// Does the sheet fill the whole disc around the crossing (centre c, radius r)? Sixteen cells
// of equal area (8 sectors, inside and outside r/√2) must each hold a fair share of its
// points. An edge, a hole or a gap anywhere in the ball fails, and with it the fast path:
// only a fully sampled disc makes the density that the hole and edge tests rely on true.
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

// The clean case, cheaply: one sheet with the cloud's noise around the ray. A trimmed
// least-squares quadric (fit_single_sheet) at the radius the normal-noise target asks for,
// refitted at its crossing until that stays put. Gives up as soon as anything looks unusual
// (residuals with structure, a sparse or lopsided sheet, a grazing ray, a hole or an edge),
// leaving the decision to the robust mixture fit (`refine`).
std::optional<Footpoint> refine_clean_sheet(const ProjectionContext& ctx, const Eigen::Vector3d& q_S, const Plane& start,
                                            double density) {
  const double sigma = ctx.scale.noise_m;
  if (!(sigma > 0)) return std::nullopt;
  const ProjectionParams& prm = ctx.params;
  const double cos_max = std::cos(prm.max_incidence_deg * kDeg);
  const RadiusLimits lim = radius_limits(ctx, density);
  const auto radius_for = [&](double layer_sigma, double lambda) {
    return std::clamp(std::max(lim.points, radius_for_normal_noise(layer_sigma, lambda, prm.target_normal_noise_deg)),
                      lim.min, lim.cap);
  };
  Eigen::Vector3d m;
  double t = 0;
  start_from_plane(start, q_S, m, t);
  double r = radius_for(sigma, density);
  bool grown_for_evidence = false;
  std::size_t sample_cap = kMaxNeighbourhood;
  std::vector<int> nb;
  std::vector<Eigen::Vector3d> local;
  constexpr int kMaxFits = 4;
  for (int fit_count = 1; fit_count <= kMaxFits; ++fit_count) {
    Eigen::Vector3d p0 = q_S + t * Eigen::Vector3d::UnitZ();
    const double thinning = 1.0 / ball_sample(ctx, p0, r, sample_cap, nb);
    if (fit_count == 1) {
      // The run's plane rests on the few points of a thin cylinder, which the noise can tilt
      // by tens of degrees; the ball's principal plane is a far better start, and exact
      // enough for the trimming band when the ball holds one sheet (else the fit fails).
      if (static_cast<int>(nb.size()) < prm.min_points) return std::nullopt;
      const Plane ball_plane = fit_plane(ctx.index.points(), nb);
      if (std::abs(ball_plane.normal.z()) < cos_max) return std::nullopt;
      m = ball_plane.normal;
      t = (ball_plane.centroid - q_S).dot(m) / m.z();
      p0 = q_S + t * Eigen::Vector3d::UnitZ();
    }
    const Eigen::Matrix3d F = frame_from_normal(m);
    to_local(ctx.index.points(), nb, F, p0, local);
    const SingleSheetFit fit = fit_single_sheet(local, r, sigma);
    const SurfaceLayer& layer = fit.layer;
    if (fit.verdict == SheetVerdict::undecided && !grown_for_evidence) {
      // One sheet or two? Twice the radius brings up to four times the points, as long as
      // the quadric still holds there; the normal only gains from it. A ball that cannot grow
      // but was subsampled brings twice the points at the same radius.
      const double r_grown = std::min({2.0 * r, lim.cap, curvature_radius_limit(layer, r)});
      if (r_grown > 1.3 * r || thinning > 1.5) {
        grown_for_evidence = true;
        if (r_grown > 1.3 * r) {
          r = r_grown;
        } else {
          sample_cap = 2 * kMaxNeighbourhood;
        }
        continue;
      }
    }
    if (fit.verdict != SheetVerdict::one_sheet) return std::nullopt;
    if (!is_surface_sheet(ctx, layer, local, r, thinning)) return std::nullopt;
    const Eigen::Vector3d d_L = F.transpose() * Eigen::Vector3d::UnitZ();
    const std::optional<double> tau = ray_crossing(layer, d_L, r);
    if (!tau || std::abs(*tau) > 0.5 * r) return std::nullopt;
    if (!fills_the_disc(local, layer, *tau * d_L.head<2>(), r)) return std::nullopt;
    t += *tau;
    const Eigen::Vector2d g = layer.gradient(*tau * d_L.x(), *tau * d_L.y(), r);
    Eigen::Vector3d m_new = (F * Eigen::Vector3d(-g.x(), -g.y(), 1.0)).normalized();
    if (m_new.z() > 0) m_new = -m_new;
    if (std::abs(m_new.z()) < cos_max) return std::nullopt;
    // The radius the measured density and scatter ask for, well inside the curvature radius
    // (kept once grown for evidence, within the curvature limit it was grown to).
    const double lambda = responsibility_sum(layer) * thinning / (std::numbers::pi * r * r);
    const double r_new = grown_for_evidence ? r
                                            : std::min(radius_for(layer.sigma, lambda),
                                                       std::max(curvature_radius_limit(layer, r), std::min(lim.points, r)));
    // Settled when refitting would not change the neighbourhood: the crossing moved by less
    // than the noise, the normal by a few degrees, and the radius is the one asked for. (The
    // quadric is exact at any point of the patch; recentring only matters once it is far.)
    const bool settled = std::abs(*tau) <= std::max(prm.tolerance_m, sigma) && m_new.dot(m) > std::cos(5.0 * kDeg) &&
                         r_new > 0.85 * r && r_new < 1.15 * r;
    m = m_new;
    if (settled) {
      Footpoint fp;
      fp.iterations = fit_count;
      finish_footpoint(ctx, q_S, t, m, nb, layer, r, fp);
      if (fp.ok()) return fp;
      return std::nullopt;
    }
    r = r_new;
  }
  return std::nullopt;
}

// The robust path: a mixture of one or two quadric sheets and a uniform background
// (fit_layers), from the plane of one run of the selection cylinder.
Attempt refine(const ProjectionContext& ctx, const Eigen::Vector3d& q_S, const Plane& start, double density) {
  const auto& P = ctx.index.points();
  const ProjectionParams& prm = ctx.params;
  const double cos_max = std::cos(prm.max_incidence_deg * kDeg);
  const double spacing = ctx.scale.median_spacing_m;
  const RadiusLimits lim = radius_limits(ctx, density);
  const double r_cap = lim.cap;
  const double r_points = lim.points;

  Attempt out;
  Footpoint& fp = out.footpoint;
  Eigen::Vector3d m;
  double t = 0;
  start_from_plane(start, q_S, m, t);
  double r = std::clamp(r_points, lim.min, r_cap);
  bool radius_settled = false;
  bool curvature_checked = false;
  int layer_growths = 0;
  double r_evidence = 0;  // the radius grown to for evidence of a second sheet, if any
  double verified_r = -1;  // the radius at which the sheet taken last passed extends_beyond
  std::vector<int> nb;
  std::vector<Eigen::Vector3d> local;
  LayeredFit fit;
  const SurfaceLayer* layer = nullptr;
  Eigen::Matrix3d F;
  double tau = 0;
  double previous_tau = 0;
  bool converged = false;
  int it = 0;
  for (; it < prm.max_iterations; ++it) {
    const Eigen::Vector3d p0 = q_S + t * Eigen::Vector3d::UnitZ();
    // Counts of the subsample, scaled by this, are counts of the whole neighbourhood.
    const double thinning = 1.0 / ball_sample(ctx, p0, r, kMaxNeighbourhood, nb);
    // In cloud order: the mixture's subset and seeds are drawn by position in the list, so
    // the fit then depends on the cloud alone, not on how the index stores it.
    std::sort(nb.begin(), nb.end(), [&](int a, int b) { return ctx.index.cloud_index(a) < ctx.index.cloud_index(b); });
    if (static_cast<int>(nb.size()) < prm.min_points) {
      fp.status = FootpointStatus::too_few_points;
      out.surface_found = true;
      return out;
    }
    if (!layer) {
      // No sheet to orient the frame by yet (the start, or a neighbourhood where none was a
      // surface): the frame is the ball's robust plane. The start plane may lean on a cluster
      // of outliers, and a height field in a frame tilted far from the surface sees it thick.
      if (const std::optional<Eigen::Vector3d> n = robust_plane_normal(P, nb, 2.5 * ctx.scale.noise_m)) m = *n;
    }
    F = frame_from_normal(m);
    to_local(P, nb, F, p0, local);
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
        // The noise rule below may still grow it (a second sheet found halves the points of
        // the first), never shrink it below the evidence; the curvature was respected.
        curvature_checked = true;
        r = r_evidence = r_grown;
        continue;
      }
    }
    const Eigen::Vector3d d_L = F.transpose() * Eigen::Vector3d::UnitZ();
    // First layer along the ray that is a surface: thin against the ball and spread across it.
    std::optional<double> best;
    bool grazing_seen = false;
    // A sheet thicker than the cloud's noise is not one surface: a cluster of outliers, or two
    // sheets a few noise levels apart (a thin plate) that a larger neighbourhood will tell
    // apart; only at the largest neighbourhood is a sheet of up to 3 noise levels taken.
    const double max_sigma = std::min(0.2 * r, (r < r_cap ? 1.3 : 3.0) * ctx.scale.noise_m + 0.1 * spacing);
    for (const auto& l : fit.layers) {
      if (l.sigma_across(r) > max_sigma) continue;
      if (!is_surface_sheet(ctx, l, local, r, thinning)) continue;
      // A cluster, not a surface; at the largest neighbourhood a sheet with a cluster mixed
      // into it fails too, and is still better taken than nothing.
      // Tested once per neighbourhood radius: recentring at the same radius keeps the sheet.
      if (r < r_cap && r != verified_r && !extends_beyond(ctx, l, F, p0, r)) continue;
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
    verified_r = r;
    tau = *best;
    // Two interpretations of the same patch (e.g. two maps of one surface a fraction of a
    // millimetre apart) can make recentring alternate between them forever: when the step
    // flips sign without shrinking, take half of it, so the centre settles between the two.
    if (tau * previous_tau < 0 && std::abs(tau) > 0.5 * std::abs(previous_tau)) tau *= 0.5;
    previous_tau = tau;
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
      // Grow the neighbourhood until the normal's noise meets the target. Then, with the
      // curvature now measured over the larger disc, stay well inside the curvature radius
      // so the quadric height field holds.
      radius_settled = true;
      const double lambda = std::max(responsibility_sum(*layer), 1.0) / (std::numbers::pi * r * r) * thinning;
      const double r_noise = radius_for_normal_noise(layer->sigma, lambda, prm.target_normal_noise_deg);
      const double r_new = std::clamp(std::max({r_points, r_noise, r_evidence}), lim.min, r_cap);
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
    if (std::abs(tau) <= std::max(prm.tolerance_m, 0.5 * layer->sigma / std::sqrt(std::max(responsibility_sum(*layer), 1.0)))) {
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
  finish_footpoint(ctx, q_S, t, m, nb, *layer, r, fp);
  return out;
}

// Two sheets along the ray in one run (a thin plate's faces, closer than the cylinder radius):
// two parallel planes with Gaussian scatter, one normal and two offsets, fitted by EM to the
// ball of three cylinder radii around the run (the cylinder alone holds too few points to
// tilt a plane right). Two modes further apart than twice the sum of their spreads, with next
// to nothing between them, are two sheets whatever the noise (one sheet split in two gives a
// ratio of 1.3, a curved one's uniform spread of heights 1.7, and fills the middle): the
// front one is kept, as the first surface along the ray, and the half-space behind the
// midpoint is left out of the fits. Closer modes, or a mode that is a compact cluster (outliers
// in front of a surface), are the mixture fit's to separate.
std::optional<FarSheetClip> far_twin(const ProjectionContext& ctx, std::vector<int>& run, const Plane& plane,
                                     double R) {
  const auto& P = ctx.index.points();
  const int min_points = ctx.params.min_points;
  if (static_cast<int>(run.size()) < min_points) return std::nullopt;
  std::vector<int> nb;
  (void)ctx.index.ball_sample(plane.centroid, 3.0 * R, 600, nb);
  const std::size_t n = nb.size();
  if (static_cast<int>(n) < 4 * min_points) return std::nullopt;
  const Eigen::Vector3d o = plane.centroid;
  std::vector<Eigen::Vector3d> d(n);
  for (std::size_t k = 0; k < n; ++k) d[k] = P[static_cast<std::size_t>(nb[k])] - o;
  Eigen::Vector3d back = -fit_plane(P, nb).normal;  // away from the viewer
  std::vector<double> e(n), r0(n);
  const auto offsets = [&] {
    for (std::size_t k = 0; k < n; ++k) e[k] = d[k].dot(back);
  };
  offsets();
  std::vector<double> sorted = e;
  std::sort(sorted.begin(), sorted.end());
  double mu[2] = {sorted[n / 4], sorted[3 * n / 4]};
  const double floor_s = 0.01 * ctx.scale.median_spacing_m + 1e-9;
  double s[2] = {std::max(0.5 * (mu[1] - mu[0]), floor_s), std::max(0.5 * (mu[1] - mu[0]), floor_s)};
  double w[2] = {0.5, 0.5};
  for (int it = 0; it < 30; ++it) {
    double sw[2] = {0, 0}, se[2] = {0, 0};
    Eigen::Vector3d sd[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    for (std::size_t k = 0; k < n; ++k) {
      double l[2];
      for (int j = 0; j < 2; ++j) {
        const double z = (e[k] - mu[j]) / s[j];
        l[j] = w[j] / s[j] * std::exp(-0.5 * z * z);
      }
      const double tot = l[0] + l[1];
      r0[k] = tot > 0 ? l[0] / tot : (std::abs(e[k] - mu[0]) < std::abs(e[k] - mu[1]) ? 1.0 : 0.0);
      const double rr[2] = {r0[k], 1.0 - r0[k]};
      for (int j = 0; j < 2; ++j) {
        sw[j] += rr[j];
        sd[j] += rr[j] * d[k];
      }
    }
    if (sw[0] < 3 || sw[1] < 3) return std::nullopt;
    // The shared normal: least scatter within the two modes together.
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    const Eigen::Vector3d c[2] = {sd[0] / sw[0], sd[1] / sw[1]};
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d a = d[k] - c[0], b = d[k] - c[1];
      S.noalias() += r0[k] * a * a.transpose() + (1.0 - r0[k]) * b * b.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(S);
    Eigen::Vector3d nrm = eig.eigenvectors().col(0);
    if (nrm.dot(back) < 0) nrm = -nrm;
    back = nrm;
    offsets();
    double see[2] = {0, 0};
    for (std::size_t k = 0; k < n; ++k) {
      se[0] += r0[k] * e[k];
      se[1] += (1.0 - r0[k]) * e[k];
    }
    for (int j = 0; j < 2; ++j) mu[j] = se[j] / sw[j];
    for (std::size_t k = 0; k < n; ++k) {
      see[0] += r0[k] * (e[k] - mu[0]) * (e[k] - mu[0]);
      see[1] += (1.0 - r0[k]) * (e[k] - mu[1]) * (e[k] - mu[1]);
    }
    for (int j = 0; j < 2; ++j) {
      s[j] = std::max(std::sqrt(see[j] / sw[j]), floor_s);
      w[j] = sw[j] / static_cast<double>(n);
    }
  }
  if (mu[0] > mu[1]) {
    std::swap(mu[0], mu[1]);
    std::swap(s[0], s[1]);
    std::swap(w[0], w[1]);
  }
  const double sep = mu[1] - mu[0], mid = 0.5 * (mu[0] + mu[1]);
  std::size_t between = 0;
  for (double v : e) between += std::abs(v - mid) < 0.15 * sep;
  if (sep <= 2.0 * (s[0] + s[1]) || w[0] < 0.15 || w[1] < 0.15 || static_cast<double>(between) > 0.08 * static_cast<double>(n)) {
    return std::nullopt;
  }
  if (std::abs(back.z()) < std::cos(ctx.params.max_incidence_deg * kDeg)) return std::nullopt;
  // Both modes must be sheets across the ball, not a cluster of outliers in front of one:
  // each spread in its plane at least half as widely as a uniform disc (variance r²/4 per axis).
  const Eigen::Matrix3d Fb = frame_from_normal(back);
  for (int j = 0; j < 2; ++j) {
    double sw = 0;
    Eigen::Vector2d m1 = Eigen::Vector2d::Zero();
    Eigen::Matrix2d m2 = Eigen::Matrix2d::Zero();
    for (std::size_t k = 0; k < n; ++k) {
      const bool in_front = e[k] < mid;
      if (in_front != (j == 0)) continue;
      const Eigen::Vector2d xy = (Fb.transpose() * d[k]).head<2>();
      sw += 1;
      m1 += xy;
      m2 += xy * xy.transpose();
    }
    if (sw < 3) return std::nullopt;
    m1 /= sw;
    const Eigen::Matrix2d cov = m2 / sw - m1 * m1.transpose();
    const double r_ball = 3.0 * R;
    if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvalues()[0] < 0.125 * r_ball * r_ball) return std::nullopt;
  }
  const FarSheetClip clip{back, back.dot(o) + mid};
  std::vector<int> front;
  for (int i : run) {
    if (back.dot(P[static_cast<std::size_t>(i)]) <= clip.offset) front.push_back(i);
  }
  if (static_cast<int>(front.size()) < 3) return std::nullopt;
  run = std::move(front);
  return clip;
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
  std::sort(cand.begin(), cand.end(), [&](int a, int b) {
    const double za = P[static_cast<std::size_t>(a)].z(), zb = P[static_cast<std::size_t>(b)].z();
    return za != zb ? za < zb : a < b;  // ties by index: the same order however sorted
  });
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
      std::vector<int> run(cand.begin() + static_cast<std::ptrdiff_t>(begin), cand.begin() + static_cast<std::ptrdiff_t>(end));
      // A sheet crossed at incidence φ fills the cylinder over a length 2ρ tan φ along the
      // ray; a run far longer than that at the largest incidence allowed means the ray grazes,
      // or that it runs on through a closed surface's silhouette to its far side (the noise
      // there bridges the gap). Only the fits can tell: they get the run's front part, as
      // long as a sheet at the largest incidence could be, and the ray is `grazing` unless
      // they find it ok there.
      bool long_run = false;
      if (static_cast<int>(run.size()) >= prm.min_points) {
        const double longest = 0.9 * 2.0 * R * std::tan(prm.max_incidence_deg * kDeg);
        const double t5 = P[static_cast<std::size_t>(run[run.size() / 20])].z();
        const double t95 = P[static_cast<std::size_t>(run[run.size() - 1 - run.size() / 20])].z();
        if (t95 - t5 > longest) {
          long_run = true;
          run.erase(std::find_if(run.begin(), run.end(), [&](int i) { return P[static_cast<std::size_t>(i)].z() > t5 + longest; }),
                    run.end());
        }
      }
      Plane plane = fit_plane(P, run);
      ProjectionContext run_ctx = ctx;
      const std::optional<FarSheetClip> clip = far_twin(ctx, run, plane, R);
      if (clip) {
        plane = fit_plane(P, run);  // of the front sheet alone
        run_ctx.clip = &*clip;
      }
      plane.z_first = P[static_cast<std::size_t>(run.front())].z();
      plane.z_last = P[static_cast<std::size_t>(run.back())].z();
      const double density = static_cast<double>(run.size()) * std::max(std::abs(plane.normal.z()), 0.1) /
                             (std::numbers::pi * R * R);
      // The clean sheet answers only when sure; every other outcome (a second sheet, outliers,
      // a hole, an edge, grazing, not a surface at all) is the mixture fit's to decide.
      if (std::optional<Footpoint> clean = refine_clean_sheet(run_ctx, q_S, plane, density)) return *clean;
      Attempt a = refine(run_ctx, q_S, plane, density);
      if (long_run && !a.footpoint.ok()) {
        fp.status = FootpointStatus::grazing;
        return fp;
      }
      if (a.surface_found) return a.footpoint;
    }
    begin = end;
  }
  fp.status = FootpointStatus::miss;
  return fp;
}

}  // namespace vbic::planning::detail
