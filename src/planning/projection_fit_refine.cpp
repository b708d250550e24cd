// A footpoint refined along its ray: the clean single sheet, then the robust mixture (projection_fit_steps.hpp).
#include "projection_fit_steps.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace vbic::planning::detail::fit {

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

}  // namespace vbic::planning::detail::fit
