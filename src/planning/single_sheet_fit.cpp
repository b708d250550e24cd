// The single-sheet fit of a footpoint's neighbourhood (layered_surface_fit.hpp): a trimmed
// least-squares quadric, and the test of its residuals that says whether one clean sheet with
// the cloud's noise explains them.
#include "height_field_basis.hpp"
#include "layered_surface_fit.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

namespace vbic::planning::detail {
namespace {


// Normal equations of an unweighted height-field fit over a changing set of points: a point
// enters or leaves with one rank-one update, so re-trimming the set costs only its changes.
struct HeightFieldSums {
  Mat6 A = Mat6::Zero();  // upper triangle only
  Vec6 b = Vec6::Zero();
  void update(const Vec6& f, double z, double sign) {
    for (int i = 0; i < 6; ++i) {
      const double fi = sign * f[i];
      for (int j = i; j < 6; ++j) A(i, j) += fi * f[j];
      b[i] += fi * z;
    }
  }
  // The same sums over many points at once. They are moments of (u, v) up to the fourth
  // order, 21 in all, accumulated in registers rather than through the matrix.
  template <class Keep>
  void add_all(const std::vector<Vec6>& phi, const std::vector<Eigen::Vector3d>& points, Keep&& keep) {
    double m[15] = {}, r[6] = {};
    for (std::size_t k = 0; k < phi.size(); ++k) {
      if (!keep(k)) continue;
      const double u = phi[k][1], v = phi[k][2], uu = phi[k][3], uv = phi[k][4], vv = phi[k][5], z = points[k].z();
      m[0] += 1; m[1] += u; m[2] += v; m[3] += uu; m[4] += uv; m[5] += vv;
      m[6] += uu * u; m[7] += uu * v; m[8] += uv * v; m[9] += vv * v;
      m[10] += uu * uu; m[11] += uu * uv; m[12] += uu * vv; m[13] += uv * vv; m[14] += vv * vv;
      r[0] += z; r[1] += z * u; r[2] += z * v; r[3] += z * uu; r[4] += z * uv; r[5] += z * vv;
    }
    // Upper triangle of Σ f fᵀ, f = (1, u, v, u², uv, v²), by moment.
    const double upper[21] = {m[0], m[1], m[2],  m[3],  m[4],  m[5],  m[3],  m[4],  m[6],  m[7],  m[8],
                              m[5], m[7], m[8],  m[9],  m[10], m[11], m[12], m[12], m[13], m[14]};
    int k = 0;
    for (int i = 0; i < 6; ++i) {
      for (int j = i; j < 6; ++j) A(i, j) += upper[k++];
      b[i] += r[i];
    }
  }
  [[nodiscard]] Vec6 solve() const {
    Mat6 M = A.selfadjointView<Eigen::Upper>();
    M.diagonal().array() += 1e-9 * std::max(M.trace(), 1e-300);  // as in weighted_fit
    return M.ldlt().solve(b);
  }
};

// Mean, standard deviation, skewness and excess kurtosis of a sample.
struct Moments {
  double mean = 0, sd = 0, skew = 0, excess_kurtosis = 0;
};
template <class Keep>
Moments moments_of(const std::vector<double>& e, Keep&& keep) {
  double n = 0, sum = 0;
  for (double r : e) {
    if (!keep(r)) continue;
    n += 1;
    sum += r;
  }
  Moments out;
  if (n < 2) return out;
  out.mean = sum / n;
  double m2 = 0, m3 = 0, m4 = 0;
  for (double r : e) {
    if (!keep(r)) continue;
    const double d = r - out.mean, d2 = d * d;
    m2 += d2;
    m3 += d2 * d;
    m4 += d2 * d2;
  }
  m2 /= n;
  out.sd = std::sqrt(m2);
  if (m2 > 0) {
    out.skew = m3 / n / (m2 * out.sd);
    out.excess_kurtosis = m4 / n / (m2 * m2) - 3.0;
  }
  return out;
}

// The residual test of the single-sheet fit, on the residuals inside the band (the "inliers").
// A cluster of outliers on or just in front of the sheet skews them or widens their tails (one
// further in front stays out of the band and out of the fit, unless it outnumbers the sheet);
// a second surface across the ball (a crease, a nearby face) takes points out of the band; two
// sheets a few σ apart widen the residuals and flatten their shape. The shape is measured on
// the residuals within 2.5 standard deviations of their mean, where a few strays in the band
// cannot mask it: there one Gaussian sheet has an excess kurtosis of -0.39
// (standard error 2.1/√m over m points) and 37 % of its residuals within half a standard
// deviation of the mean; two sheets 2.5σ apart about -0.8 and 30 %. The thresholds sit 2.3
// standard errors below the clean values (set by simulation, with and without 1.5 % strays:
// at 600 points two sheets pass both tests less than once in 100, a clean sheet fails one of
// them about 3 times in 100 and is then tested on more points).
SheetVerdict test_residuals(const std::vector<double>& e, double sigma, std::size_t in_front, std::size_t total) {
  const auto m = static_cast<double>(e.size());
  if (e.size() < 30 || m < 0.6 * static_cast<double>(total)) return SheetVerdict::structured;
  if (static_cast<double>(in_front) > 0.5 * m) return SheetVerdict::structured;
  const Moments band = moments_of(e, [](double) { return true; });
  if (!(band.sd > 0) || band.sd > 1.3 * sigma) return SheetVerdict::structured;
  if (std::abs(band.skew) > 3.0 * std::sqrt(6.0 / m)) return SheetVerdict::structured;
  // Heavy tails in the band: a wider cluster mixed into the sheet (one Gaussian trimmed at the
  // band, ±3.5σ, has an excess kurtosis of -0.06; -0.10 at ±3.26σ, where the band sat while the
  // noise estimate ran 7 % low).
  if (band.excess_kurtosis > -0.06 + 3.0 * std::sqrt(24.0 / m)) return SheetVerdict::structured;
  const auto central = [&](double r) { return std::abs(r - band.mean) < 2.5 * band.sd; };
  const Moments shape = moments_of(e, central);
  double kept = 0, core = 0;
  for (double r : e) {
    if (!central(r)) continue;
    kept += 1;
    core += std::abs(r - shape.mean) < 0.5 * shape.sd ? 1.0 : 0.0;
  }
  core /= std::max(kept, 1.0);
  if (shape.excess_kurtosis < -0.39 - 2.3 * 2.1 / std::sqrt(kept)) return SheetVerdict::undecided;
  if (core < 0.37 - 2.3 * 0.45 / std::sqrt(kept)) return SheetVerdict::undecided;
  return SheetVerdict::one_sheet;
}

}  // namespace


SingleSheetFit fit_single_sheet(const std::vector<Eigen::Vector3d>& points_L, double radius, double noise_sigma) {
  SingleSheetFit fit;
  const std::size_t n = points_L.size();
  if (n < 30 || !(radius > 0) || !(noise_sigma > 0)) return fit;
  std::vector<Vec6> phi(n);
  for (std::size_t i = 0; i < n; ++i) phi[i] = basis(points_L[i].x() / radius, points_L[i].y() / radius);
  // Trimmed least squares: the band starts a little wider around the plane z = 0 (the start
  // may be tilted by a few degrees) and narrows to ±3.5σ around the fit (not ±3σ: the cloud's
  // noise estimate runs a few per cent low); a few re-trims settle it.
  std::vector<char> inside(n, 0);
  for (std::size_t i = 0; i < n; ++i) inside[i] = std::abs(points_L[i].z()) < 4.5 * noise_sigma ? 1 : 0;
  HeightFieldSums sums;
  sums.add_all(phi, points_L, [&](std::size_t i) { return inside[i] != 0; });
  const double band = 3.5 * noise_sigma;
  Vec6 c = sums.solve();
  for (int pass = 0; pass < 4; ++pass) {
    std::size_t changes = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const char now = std::abs(points_L[i].z() - c.dot(phi[i])) < band ? 1 : 0;
      if (now == inside[i]) continue;
      inside[i] = now;
      sums.update(phi[i], points_L[i].z(), now ? 1.0 : -1.0);
      ++changes;
    }
    if (changes == 0) break;
    c = sums.solve();
  }
  SurfaceLayer& layer = fit.layer;
  layer.coeffs = c;
  layer.responsibility.assign(n, 0.0);
  std::vector<double> residual_in_band;
  residual_in_band.reserve(n);
  std::size_t in_front = 0;  // beyond the band on the viewer's side (+z)
  double ss = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = points_L[i].z() - c.dot(phi[i]);
    if (std::abs(e) < band) {
      residual_in_band.push_back(e);
      ss += e * e;
      layer.responsibility[i] = 1.0;
    } else if (e > 0) {
      ++in_front;
    }
  }
  layer.sigma = std::sqrt(ss / static_cast<double>(std::max<std::size_t>(residual_in_band.size(), 1)));
  layer.weight = static_cast<double>(residual_in_band.size()) / static_cast<double>(n);
  fit.verdict = test_residuals(residual_in_band, noise_sigma, in_front, n);
  return fit;
}

}  // namespace vbic::planning::detail
