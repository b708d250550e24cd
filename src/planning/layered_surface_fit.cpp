#include "layered_surface_fit.hpp"

#include "height_field_basis.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

namespace vbic::planning::detail {
namespace {


struct Problem {
  std::vector<Vec6> phi;  // basis per point
  std::vector<double> z;
  double radius = 0;
  double log_area = 0;    // log of the disc area: a layer is uniform across the ball
  double log_volume = 0;  // log of the ball volume: the background is uniform in it
  int coeff_count = 6;
  double sigma_floor = 0;
  [[nodiscard]] std::size_t size() const { return z.size(); }
};

// Weighted least squares for the height-field coefficients; small fixed-size loops beat a
// general matrix product at these sizes.
Vec6 weighted_fit(const Problem& p, const double* w) {
  Mat6 A = Mat6::Zero();
  Vec6 b = Vec6::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec6 f = w[i] * p.phi[i];
    A.noalias() += f * p.phi[i].transpose();
    b += p.z[i] * f;
  }
  // A touch of ridge keeps a neighbourhood that is a line of points solvable; it is tiny
  // against any well-spread set.
  A.diagonal().array() += 1e-9 * std::max(A.trace(), 1e-300);
  Vec6 c = Vec6::Zero();
  if (p.coeff_count == 6) {
    c = A.ldlt().solve(b);
  } else {
    c.head<3>() = A.topLeftCorner<3, 3>().ldlt().solve(b.head<3>());
  }
  return c;
}

double residual(const Problem& p, const SurfaceLayer& layer, std::size_t i) {
  return p.z[i] - layer.coeffs.dot(p.phi[i]);
}

std::vector<double> residuals(const Problem& p, const SurfaceLayer& layer) {
  std::vector<double> r(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) r[i] = residual(p, layer, i);
  return r;
}

// E-step: responsibilities of each layer (and the background) for every point; returns the
// log-likelihood.
double e_step(const Problem& p, std::vector<SurfaceLayer>& layers, double background_weight,
              double* background_sum, bool want_loglik = false) {
  const std::size_t n = p.size();
  const std::size_t K = layers.size();
  const double log_norm = 0.5 * std::log(2.0 * std::numbers::pi);
  const double lb = background_weight * std::exp(-p.log_volume);
  double log_scale[2] = {0, 0};
  double inv_sigma[2] = {0, 0};
  for (std::size_t k = 0; k < K; ++k) {
    layers[k].responsibility.resize(n);
    log_scale[k] = std::log(layers[k].weight) - log_norm - std::log(layers[k].sigma) - p.log_area;
    inv_sigma[k] = 1.0 / layers[k].sigma;
  }
  double loglik = 0;
  double bsum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double like[2] = {0, 0};
    double total = lb;
    for (std::size_t k = 0; k < K; ++k) {
      const double r = residual(p, layers[k], i) * inv_sigma[k];
      like[k] = r * r < 100.0 ? std::exp(log_scale[k] - 0.5 * r * r) : 0.0;  // beyond 10σ: nil
      total += like[k];
    }
    total = std::max(total, 1e-300);
    for (std::size_t k = 0; k < K; ++k) layers[k].responsibility[i] = like[k] / total;
    bsum += lb / total;
    if (want_loglik) loglik += std::log(total);
  }
  if (background_sum) *background_sum = bsum;
  return loglik;
}

// M-step for one layer from its responsibilities.
void m_step(const Problem& p, SurfaceLayer& l) {
  double sum = 0;
  for (double r : l.responsibility) sum += r;
  if (sum < 1e-9) {
    l.weight = 1e-12;
    return;
  }
  l.coeffs = weighted_fit(p, l.responsibility.data());
  double ss = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double e = residual(p, l, i);
    ss += l.responsibility[i] * e * e;
  }
  l.sigma = std::max(std::sqrt(ss / sum), p.sigma_floor);
  l.weight = sum / static_cast<double>(p.size());
}

// M-step for two parallel sheets: one shared shape (slopes and curvatures), an offset and a
// scatter each. The far face of a thin plate is parallel to the near one, and three extra
// parameters instead of eight let a second sheet be recognised from fewer points.
void m_step_parallel(const Problem& p, std::vector<SurfaceLayer>& layers) {
  // Normal equations of [shape (5), offset_0, offset_1]: the shape block sees the summed
  // weight of a point, each offset only its own layer's; assembled per point in O(5²).
  using Vec5 = Eigen::Matrix<double, 5, 1>;
  using Mat5 = Eigen::Matrix<double, 5, 5>;
  Mat5 S = Mat5::Zero();
  Vec5 cross[2] = {Vec5::Zero(), Vec5::Zero()};
  double diag[2] = {0, 0}, rhs_offset[2] = {0, 0}, resp_sum[2] = {0, 0};
  Vec5 rhs_shape = Vec5::Zero();
  const double inv_var[2] = {1.0 / (layers[0].sigma * layers[0].sigma), 1.0 / (layers[1].sigma * layers[1].sigma)};
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec5 f = p.phi[i].tail<5>();
    double w_total = 0;
    for (std::size_t k = 0; k < 2; ++k) {
      const double r = layers[k].responsibility[i];
      resp_sum[k] += r;
      const double w = r * inv_var[k];
      w_total += w;
      cross[k] += w * f;
      diag[k] += w;
      rhs_offset[k] += w * p.z[i];
    }
    S.noalias() += (w_total * f) * f.transpose();
    rhs_shape += (w_total * p.z[i]) * f;
  }
  using Vec7 = Eigen::Matrix<double, 7, 1>;
  using Mat7 = Eigen::Matrix<double, 7, 7>;
  Mat7 A = Mat7::Zero();
  Vec7 b = Vec7::Zero();
  A.topLeftCorner<5, 5>() = S;
  b.head<5>() = rhs_shape;
  for (int k = 0; k < 2; ++k) {
    A.block<5, 1>(0, 5 + k) = cross[k];
    A.block<1, 5>(5 + k, 0) = cross[k].transpose();
    A(5 + k, 5 + k) = diag[k];
    b[5 + k] = rhs_offset[k];
  }
  if (p.coeff_count == 3) {  // planes: no curvature terms
    for (int j = 2; j < 5; ++j) {
      A.row(j).setZero();
      A.col(j).setZero();
      A(j, j) = 1.0;
      b[j] = 0.0;
    }
  }
  A.diagonal().array() += 1e-9 * std::max(A.trace(), 1e-300);
  const Vec7 c = A.ldlt().solve(b);
  for (std::size_t k = 0; k < 2; ++k) {
    SurfaceLayer& l = layers[k];
    l.coeffs[0] = c[5 + static_cast<Eigen::Index>(k)];
    l.coeffs.tail<5>() = c.head<5>();
    if (resp_sum[k] < 1e-9) {
      l.weight = 1e-12;
      continue;
    }
    double ss = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double e = residual(p, l, i);
      ss += l.responsibility[i] * e * e;
    }
    l.sigma = std::max(std::sqrt(ss / resp_sum[k]), p.sigma_floor);
    l.weight = resp_sum[k] / static_cast<double>(p.size());
  }
}

void m_step_all(const Problem& p, std::vector<SurfaceLayer>& layers) {
  if (layers.size() == 2) {
    m_step_parallel(p, layers);
  } else {
    for (auto& l : layers) m_step(p, l);
  }
}

// Expectation-maximisation over the layers and the uniform background; returns the
// log-likelihood at the end.
double run_em(const Problem& p, std::vector<SurfaceLayer>& layers, double& background_weight,
              int iterations) {
  const auto n = static_cast<double>(p.size());
  double loglik = -std::numeric_limits<double>::infinity();
  for (int it = 0; it < iterations; ++it) {
    double background_sum = 0;
    e_step(p, layers, background_weight, &background_sum);
    // Converged when no layer's offset, slopes or scatter moves by more than 1 % of its
    // scatter: further iterations would not change the crossing or the normal.
    // (Only those are kept from before the step: copying whole layers would copy their
    // responsibilities too.)
    Eigen::Vector4d before[2];
    for (std::size_t k = 0; k < layers.size(); ++k) before[k] << layers[k].coeffs.head<3>(), layers[k].sigma;
    m_step_all(p, layers);
    bool settled = true;
    for (std::size_t k = 0; k < layers.size(); ++k) {
      const double tol = 0.01 * layers[k].sigma;
      settled = settled && std::abs(layers[k].sigma - before[k][3]) < tol &&
                (layers[k].coeffs.head<3>() - before[k].head<3>()).cwiseAbs().maxCoeff() < tol;
    }
    background_weight = std::max(background_sum / n, 1e-4);
    if (settled) break;
  }
  loglik = e_step(p, layers, background_weight, nullptr, true);
  return loglik;
}

Problem make_problem(const std::vector<Eigen::Vector3d>& points_L, const std::vector<std::size_t>& ids,
                     double radius, int coeff_count) {
  Problem p;
  p.radius = radius;
  p.coeff_count = coeff_count;
  p.log_area = std::log(std::numbers::pi * radius * radius);
  p.log_volume = std::log(4.0 / 3.0 * std::numbers::pi * radius * radius * radius);
  p.sigma_floor = std::max(1e-7, 1e-5 * radius);
  p.phi.reserve(ids.size());
  p.z.reserve(ids.size());
  for (std::size_t i : ids) {
    p.phi.push_back(basis(points_L[i].x() / radius, points_L[i].y() / radius));
    p.z.push_back(points_L[i].z());
  }
  return p;
}

double quantile(std::vector<double> v, double q) {
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// Robust start. With a known noise level, the sheet holding the most points within a narrow
// band wins (MSAC over planes through point triples, drawn deterministically): a dense
// cluster of outliers off the surface then cannot tilt or lift the start, as it can a
// least-squares fit. Without one, least squares trimmed at 3 MADs.
SurfaceLayer initial_layer(const Problem& p, double prior_sigma) {
  const std::size_t m = p.size();
  SurfaceLayer first;
  std::vector<double> w(m, 1.0);
  first.coeffs = weighted_fit(p, w.data());
  if (prior_sigma > 0) {
    const double band = 2.5 * std::max(prior_sigma, p.sigma_floor);
    const auto score = [&](const Vec6& c) {
      double total = 0;
      for (std::size_t i = 0; i < m; ++i) {
        const double e = (p.z[i] - c.dot(p.phi[i])) / band;
        if (e * e < 1.0) total += 1.0 - e * e;
      }
      return total;
    };
    Vec6 best = first.coeffs;
    double best_score = score(best);
    std::uint64_t state = 0x243F6A8885A308D3ull ^ m;
    const auto next = [&] {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      return static_cast<std::size_t>((state >> 33) % m);
    };
    for (int trial = 0; trial < 48; ++trial) {
      const std::size_t i = next(), j = next(), k = next();
      if (i == j || j == k || i == k) continue;
      // Plane z = c0 + c1 u + c2 v through the three points (u, v scaled by the radius).
      Eigen::Matrix3d A;
      Eigen::Vector3d b;
      for (int r = 0; r < 3; ++r) {
        const std::size_t q = r == 0 ? i : (r == 1 ? j : k);
        A.row(r) << 1.0, p.phi[q][1], p.phi[q][2];
        b[r] = p.z[q];
      }
      if (std::abs(A.determinant()) < 1e-6) continue;
      Vec6 c = Vec6::Zero();
      c.head<3>() = A.partialPivLu().solve(b);
      const double sc = score(c);
      if (sc > best_score) {
        best_score = sc;
        best = c;
      }
    }
    for (std::size_t i = 0; i < m; ++i) w[i] = std::abs(p.z[i] - best.dot(p.phi[i])) < band ? 1.0 : 0.0;
    first.coeffs = weighted_fit(p, w.data());
    first.sigma = std::max(prior_sigma, p.sigma_floor);
    double inliers = 0;
    for (double v : w) inliers += v;
    first.weight = std::clamp(inliers / static_cast<double>(m), 0.2, 0.95);
    return first;
  }
  std::vector<double> abs_res = residuals(p, first);
  for (double& r : abs_res) r = std::abs(r);
  const double scale = std::max(1.4826 * quantile(abs_res, 0.5), p.sigma_floor);
  for (std::size_t i = 0; i < m; ++i) w[i] = abs_res[i] < 3.0 * scale ? 1.0 : 0.0;
  first.coeffs = weighted_fit(p, w.data());
  abs_res = residuals(p, first);
  for (double& r : abs_res) r = std::abs(r);
  first.sigma = std::max(1.4826 * quantile(abs_res, 0.5), p.sigma_floor);
  first.weight = 0.9;
  return first;
}

// Screens for a second sheet and, if the residuals suggest one, returns a two-layer start.
// Two sheets a few sigma apart flatten the residual distribution (negative excess kurtosis)
// or skew it; a single noisy sheet does neither.
// `force`: return the start even if the residuals' shape does not ask for it (the sheet is
// thicker than the cloud's noise allows).
std::vector<SurfaceLayer> second_layer_candidate(const Problem& p, const SurfaceLayer& one, bool force) {
  // Residuals within 3σ of the single sheet: outliers beyond would hide a flattened core.
  std::vector<double> inlier_res;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double e = residual(p, one, i);
    if (one.responsibility[i] > 0.5 && std::abs(e) < 3.0 * one.sigma) inlier_res.push_back(e);
  }
  if (inlier_res.size() < 40) return {};
  const auto ni = static_cast<double>(inlier_res.size());
  double m1 = 0;
  for (double r : inlier_res) m1 += r;
  m1 /= ni;
  double m2 = 0, m3 = 0, m4 = 0;
  for (double r : inlier_res) {
    const double d = r - m1;
    m2 += d * d;
    m3 += d * d * d;
    m4 += d * d * d * d;
  }
  m2 /= ni;
  m3 /= ni;
  m4 /= ni;
  const double sd = std::sqrt(m2);
  const double skew = m3 / (m2 * sd);
  const double excess_kurtosis = m4 / (m2 * m2) - 3.0;
  // Share of residuals within half a standard deviation of the middle: 0.38 for one Gaussian
  // sheet (0.40 once trimmed), about 0.31 for two sheets 2.5σ apart.
  const double median = quantile(inlier_res, 0.5);
  double core = 0;
  for (double r : inlier_res) core += std::abs(r - median) < 0.5 * sd ? 1.0 : 0.0;
  core /= ni;
  if (!force && !(excess_kurtosis < -0.3 || core < 0.35 || std::abs(skew) > 0.6)) return {};
  std::vector<SurfaceLayer> two{one, one};
  two[0].coeffs[0] += quantile(inlier_res, 0.8);
  two[1].coeffs[0] += quantile(inlier_res, 0.2);
  for (auto& l : two) {
    l.sigma = std::max(0.5 * one.sigma, p.sigma_floor);
    l.weight = 0.45;
  }
  return two;
}
}  // namespace

double SurfaceLayer::height(double x, double y, double radius) const {
  return coeffs.dot(basis(x / radius, y / radius));
}

Eigen::Vector2d SurfaceLayer::gradient(double x, double y, double radius) const {
  const double u = x / radius;
  const double v = y / radius;
  return Eigen::Vector2d(coeffs[1] + 2.0 * coeffs[3] * u + coeffs[4] * v,
                         coeffs[2] + coeffs[4] * u + 2.0 * coeffs[5] * v) / radius;
}

double SurfaceLayer::sigma_across(double radius) const {
  return sigma / std::sqrt(1.0 + gradient(0.0, 0.0, radius).squaredNorm());
}

LayeredFit fit_layers(const std::vector<Eigen::Vector3d>& points_L, double radius,
                      const LayeredFitOptions& options) {
  LayeredFit fit;
  fit.radius = radius;
  const std::size_t n = points_L.size();
  if (n < 6 || !(radius > 0)) return fit;
  const int coeff_count = (options.quadratic && n >= 15) ? 6 : 3;

  // The mixture is fitted on a pseudo-random subset (a hash of the position in the list, so
  // the result does not depend on how the cloud was ordered), then polished on every point.
  std::vector<std::size_t> all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = i;
  std::vector<std::size_t> subset = all;
  const auto cap = static_cast<std::size_t>(std::max(options.max_model_points, 20));
  if (n > cap) {
    const auto key = [](std::size_t i) { return (static_cast<std::uint64_t>(i) + 1) * 0x9E3779B97F4A7C15ull; };
    std::nth_element(subset.begin(), subset.begin() + static_cast<std::ptrdiff_t>(cap), subset.end(),
                     [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
    subset.resize(cap);
    std::sort(subset.begin(), subset.end());
  }
  const Problem p = make_problem(points_L, subset, radius, coeff_count);
  const auto m = subset.size();

  SurfaceLayer first = initial_layer(p, options.prior_sigma);
  std::vector<SurfaceLayer> layers{first};
  double background = 0.1;
  run_em(p, layers, background, options.max_em_iterations);

  // Polish on every point: one E-step and M-step over the whole neighbourhood, so the
  // estimate has the precision of all the points, then responsibilities for all of them.
  const Problem full = m < n ? make_problem(points_L, all, radius, coeff_count) : p;
  if (m < n) {
    e_step(full, layers, background, nullptr);
    m_step_all(full, layers);
  }
  const double loglik_one = e_step(full, layers, background, nullptr, true);

  // A second sheet is looked for on every point: the evidence for it grows with their count.
  if (options.allow_second_layer && n >= 40) {
    // A sheet much thicker than the cloud's noise is two sheets (a thin plate's faces, a few
    // noise levels apart) or not a surface: two sheets are then always tried, and weighed
    // against the thickest one sheet the noise allows when each is as thin as the noise.
    const double noise = options.prior_sigma;
    const bool too_thick = noise > 0 && layers[0].sigma_across(radius) > 1.3 * noise;
    std::vector<SurfaceLayer> two = second_layer_candidate(full, layers[0], too_thick);
    if (!two.empty() && m < n) {
      // Cheap look on the subset first: a second sheet that does not even fit it better
      // is not worth the full fit (the common case for a single noisy sheet).
      std::vector<SurfaceLayer> one_sub = layers;
      double background_sub = background;
      const double loglik_one_sub = e_step(p, one_sub, background_sub, nullptr, true);
      std::vector<SurfaceLayer> two_sub = second_layer_candidate(p, one_sub[0], too_thick);
      if (two_sub.empty()) {
        two_sub = two;
        for (auto& l : two_sub) l.responsibility.clear();
      }
      const double loglik_two_sub = run_em(p, two_sub, background_sub, options.max_em_iterations);
      const double sep_sub = std::abs(two_sub[0].coeffs[0] - two_sub[1].coeffs[0]);
      if (!(loglik_two_sub > loglik_one_sub && sep_sub > 1.5 * std::max(two_sub[0].sigma, two_sub[1].sigma))) two.clear();
    }
    if (!two.empty()) {
      double background_two = background;
      const double loglik_two = run_em(full, two, background_two, options.max_em_iterations);
      // BIC for 3 more parameters. When one sheet is too thick for the cloud's noise and each
      // of the two is not, the one sheet it is weighed against is the best one the noise
      // allows (its scatter held at 1.3 noise levels across the sheet): two sheets 2.5σ apart
      // fit only a few nats better than one sheet free to thicken, far better than one that
      // may not, and may then be as little as 1.5 (not 2) of their scatters apart.
      const bool as_thin_as_noise =
          too_thick && std::max(two[0].sigma_across(radius), two[1].sigma_across(radius)) < 1.3 * noise;
      double loglik_one_allowed = loglik_one;
      if (as_thin_as_noise) {
        std::vector<SurfaceLayer> allowed = layers;
        allowed[0].sigma *= 1.3 * noise / allowed[0].sigma_across(radius);
        loglik_one_allowed = e_step(full, allowed, background, nullptr, true);
      }
      const double gain_needed = 1.5 * std::log(static_cast<double>(n));
      const double separation = std::abs(two[0].coeffs[0] - two[1].coeffs[0]);
      const bool distinct = separation > (as_thin_as_noise ? 1.5 : 2.0) * std::max(two[0].sigma, two[1].sigma);
      const bool plausible = distinct && two[0].weight > 0.08 && two[1].weight > 0.08;
      if (plausible && loglik_two - loglik_one_allowed > gain_needed) {
        if (two[1].coeffs[0] > two[0].coeffs[0]) std::swap(two[0], two[1]);
        layers = std::move(two);
      } else if (plausible && loglik_two > loglik_one) {
        fit.ambiguous = true;  // a second sheet fits better, but not yet significantly
      }
    }
  }
  fit.layers = std::move(layers);
  fit.valid = true;
  return fit;
}

}  // namespace vbic::planning::detail
