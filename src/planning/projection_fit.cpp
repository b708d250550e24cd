// The default projection: selection cylinder, first surface layer along the ray, local quadric
// fit intersected with the ray (the footpoint stays on its ray, eq. (1)). Each layer is tried
// first as a clean single sheet (a trimmed least-squares quadric with a residual test, tens of
// microseconds), and only when that test fails with the robust mixture fit.
#include "projection_fit_steps.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace vbic::planning::detail {

namespace fit {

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

// A surface in front of the footpoint found: on a closed target, a front face sampled too
// sparsely by the ray (its few points there taken for strays, or none) lets the ray through to
// the far face. Wider around the ray the front face shows: at least min_points points well in
// front of the footpoint's tangent plane (by more than 2R, past what curvature bends a surface
// over 4R), cut off from the footpoint's surface (almost nothing between R and 2R in front of it:
// a concave surface rises there continuously), lying on a sheet (flat across, thin through: a
// compact cluster of outliers is neither) that spans the disc.
bool sheet_in_front(const ProjectionContext& ctx, const Eigen::Vector3d& q_S, const Footpoint& found, double R) {
  const auto& P = ctx.index.points();
  const double t_min = q_S.z() - ctx.params.behind_plane_m;
  const Eigen::Vector3d f_S(q_S.x(), q_S.y(), q_S.z() + found.ray_parameter);
  const Eigen::Vector3d n = found.n_WF.z() < 0 ? found.n_WF.normalized() : Eigen::Vector3d(-found.n_WF.normalized());  // towards the viewer
  std::vector<int> around;
  ctx.index.cylinder(q_S.x(), q_S.y(), 4.0 * R, around);
  std::vector<Eigen::Vector3d> front;
  int bridging = 0;
  for (const int i : around) {
    const Eigen::Vector3d& p = P[static_cast<std::size_t>(i)];
    if (p.z() < t_min) continue;
    const double h = (p - f_S).dot(n);
    if (h > 2.0 * R) {
      front.push_back(p);
    } else if (h > R) {
      ++bridging;
    }
  }
  constexpr int kMaxBridging = 2;  // strays between two sheets do not join them
  if (static_cast<int>(front.size()) < ctx.params.min_points || bridging > kMaxBridging) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : front) mean += p;
  mean /= static_cast<double>(front.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : front) cov += (p - mean) * (p - mean).transpose();
  cov /= static_cast<double>(front.size());
  const Eigen::Vector3d lambda = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvalues();  // ascending
  const bool spans_the_disc = lambda(1) >= R * R;  // in-plane spread of at least R both ways
  const bool thin = lambda(0) <= 0.04 * lambda(1);  // through it, a fifth of that at most
  return spans_the_disc && thin;
}

}  // namespace fit

using namespace fit;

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
      // The surface found must not be a far face seen through a front face sampled too sparsely
      // by the ray: then the ray crosses a surface not sampled where it crosses, a hole.
      const auto checked = [&](const Footpoint& found) {
        if (!found.ok() || !sheet_in_front(ctx, q_S, found, R)) return found;
        Footpoint hole;
        hole.status = FootpointStatus::hole;
        return hole;
      };
      if (std::optional<Footpoint> clean = refine_clean_sheet(run_ctx, q_S, plane, density)) return checked(*clean);
      Attempt a = refine(run_ctx, q_S, plane, density);
      if (long_run && !a.footpoint.ok()) {
        fp.status = FootpointStatus::grazing;
        return fp;
      }
      if (a.surface_found) return checked(a.footpoint);
    }
    begin = end;
  }
  fp.status = FootpointStatus::miss;
  return fp;
}

}  // namespace vbic::planning::detail

