#include "local_jet.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace vbic::planning::detail {
namespace {

using Vec10 = Eigen::Matrix<double, 10, 1>;
using Mat10 = Eigen::Matrix<double, 10, 10>;
constexpr int kQuadricTerms = 6;
constexpr int kCubicTerms = 10;

// Height-field basis in coordinates scaled by the largest disc, so the normal equations stay
// well conditioned: 1, u, v, u², uv, v², then the cubic terms u³, u²v, uv², v³.
Vec10 basis(double u, double v) {
  return (Vec10() << 1.0, u, v, u * u, u * v, v * v, u * u * u, u * u * v, u * v * v, v * v * v).finished();
}

// Sums of one disc's least-squares problem (all ten terms; a quadric uses the leading block).
struct Moments {
  Mat10 A = Mat10::Zero();
  Vec10 b = Vec10::Zero();
  double zz = 0;
  int n = 0;
  void add(const Eigen::Vector3d& l, double scale) {
    const Vec10 f = basis(l.x() / scale, l.y() / scale);
    A.selfadjointView<Eigen::Lower>().rankUpdate(f);
    b += l.z() * f;
    zz += l.z() * l.z();
    ++n;
  }
};

// One jet: one order over one disc.
struct Jet {
  bool valid = false;
  int order = 0;
  int terms = 0;
  double radius = 0;
  double scale = 0;  // of the basis coordinates
  int points = 0;
  Vec10 coeffs = Vec10::Zero();
  Mat10 coeffs_cov = Mat10::Zero();  // leading terms × terms block only
  double sigma = 0;                  // residual scale
  Eigen::Vector2d slope = Eigen::Vector2d::Zero();
  Eigen::Matrix2d slope_cov = Eigen::Matrix2d::Zero();

  [[nodiscard]] double height(double x, double y) const { return coeffs.dot(basis(x / scale, y / scale)); }
  [[nodiscard]] Eigen::Vector2d gradient(double x, double y) const {
    const double u = x / scale, v = y / scale;
    const Vec10& c = coeffs;
    return Eigen::Vector2d(c[1] + 2 * c[3] * u + c[4] * v + 3 * c[6] * u * u + 2 * c[7] * u * v + c[8] * v * v,
                           c[2] + c[4] * u + 2 * c[5] * v + c[7] * u * u + 2 * c[8] * u * v + 3 * c[9] * v * v) /
           scale;
  }
  // The steepest slope on the rim of the disc, in eight directions.
  [[nodiscard]] double rim_slope() const {
    double steepest = 0;
    for (int k = 0; k < 8; ++k) {
      const double a = k * std::numbers::pi / 4;
      steepest = std::max(steepest, gradient(radius * std::cos(a), radius * std::sin(a)).norm());
    }
    return steepest;
  }
};

Jet solve(const Moments& m, int order, double radius, double scale, double sigma_floor) {
  Jet jet;
  jet.order = order;
  jet.terms = order == 2 ? kQuadricTerms : kCubicTerms;
  jet.radius = radius;
  jet.scale = scale;
  jet.points = m.n;
  const int p = jet.terms;
  if (m.n <= p) return jet;
  const Eigen::MatrixXd A = m.A.topLeftCorner(p, p).selfadjointView<Eigen::Lower>();
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return jet;
  const Eigen::VectorXd c = ldlt.solve(m.b.head(p));
  if (!c.allFinite()) return jet;
  const double rss = std::max(0.0, m.zz - c.dot(m.b.head(p)));
  jet.sigma = std::max(std::sqrt(rss / (m.n - p)), sigma_floor);
  jet.coeffs.head(p) = c;
  jet.coeffs_cov.topLeftCorner(p, p) = jet.sigma * jet.sigma * ldlt.solve(Eigen::MatrixXd::Identity(p, p));
  jet.slope = c.segment<2>(1) / scale;
  jet.slope_cov = jet.coeffs_cov.block<2, 2>(1, 1) / (scale * scale);
  jet.valid = jet.slope_cov.allFinite() && jet.slope_cov.determinant() > 0;
  return jet;
}

// Do two slopes agree within `limit` standard deviations of their difference?
bool agree(const Jet& a, const Jet& b, double limit) {
  const Eigen::Vector2d d = a.slope - b.slope;
  const Eigen::Matrix2d S = a.slope_cov + b.slope_cov;
  return d.dot(S.ldlt().solve(d)) <= limit * limit;
}

// Lepski's rule over one order: the last jet that agrees with every valid one before it but
// at most one (a single smaller disc 3 standard errors off by chance, one time in a hundred,
// would otherwise veto every larger one; a bias shows against all the smaller discs at once);
// -1 if none is valid.
int lepski(const std::vector<Jet>& jets, double limit) {
  int chosen = -1;
  for (std::size_t k = 0; k < jets.size(); ++k) {
    if (!jets[k].valid) continue;
    int compared = 0, disagreements = 0;
    for (std::size_t j = 0; j < k; ++j) {
      if (!jets[j].valid) continue;
      ++compared;
      disagreements += agree(jets[k], jets[j], limit) ? 0 : 1;
    }
    if (disagreements == 0 || (disagreements == 1 && compared >= 3)) chosen = static_cast<int>(k);
  }
  return chosen;
}

// Least squares trimmed at 3 robust standard deviations (from the median absolute residual),
// three passes: the points of the first disc that a quadric keeps.
// A point of the ball: squared distance from the origin, position, and whether the fit that
// established the sheet holds it.
struct BallPoint {
  double d2;
  Eigen::Vector3d l;
  bool on_sheet;
};

std::vector<std::size_t> trimmed_first_disc(const std::vector<BallPoint>& sorted, std::size_t count, double scale,
                                            double sigma_floor) {
  // Started from the points the sheet's fit held (a cluster of outliers in the disc cannot
  // pull the first jet then), and kept by their residuals to it.
  std::vector<std::size_t> kept, candidates(count);
  for (std::size_t i = 0; i < count; ++i) {
    candidates[i] = i;
    if (sorted[i].on_sheet) kept.push_back(i);
  }
  std::vector<double> magnitude;
  for (int pass = 0; pass < 3; ++pass) {
    Moments m;
    for (std::size_t i : kept) m.add(sorted[i].l, scale);
    const Jet jet = solve(m, 2, 0, scale, 0.0);
    if (!jet.valid) break;
    magnitude.clear();
    for (std::size_t i : candidates) {
      const Eigen::Vector3d& l = sorted[i].l;
      magnitude.push_back(std::abs(l.z() - jet.height(l.x(), l.y())));
    }
    // The scale from the points kept so far: a cluster in the disc would inflate it.
    std::vector<double> sorted_magnitude;
    for (std::size_t i : kept) sorted_magnitude.push_back(magnitude[i]);
    const auto middle = sorted_magnitude.begin() + static_cast<std::ptrdiff_t>(sorted_magnitude.size() / 2);
    std::nth_element(sorted_magnitude.begin(), middle, sorted_magnitude.end());
    const double limit = 3.0 * std::max(1.4826 * *middle, sigma_floor);
    kept.clear();
    for (std::size_t j = 0; j < candidates.size(); ++j) {
      if (magnitude[j] <= limit) kept.push_back(candidates[j]);
    }
  }
  return kept;
}

// How much the residuals' correlation across the disc inflates the jets' variances, from the
// data: the residuals of `shape` averaged over cells of a third of the disc's radius. For
// independent errors a cell's mean of m residuals has variance σ²/m, so Σ m ē² / (C σ²) is
// about 1 (χ² with C degrees of freedom, over C); a map's errors are not independent (stereo
// depth errors in patches, a keyframe's pose error shared by its points), and then it is the
// design effect, the factor by which the least-squares variances understate the true ones.
// Taken only where the data refute independence (beyond the 99 % point of that χ²): below it
// the factor is noise.
double correlation_inflation(const std::vector<BallPoint>& sorted, const std::vector<char>& inlier, std::size_t end,
                             const Jet& shape) {
  constexpr int kSide = 6;  // cells of r/3 across the disc's diameter
  std::array<double, kSide * kSide> sum{};
  std::array<int, kSide * kSide> count{};
  double ss = 0;
  int n = 0;
  const double cell = shape.radius / 3.0;
  for (std::size_t i = 0; i < end; ++i) {
    if (!inlier[i]) continue;
    const Eigen::Vector3d& l = sorted[i].l;
    const double e = l.z() - shape.height(l.x(), l.y());
    const int ix = std::clamp(static_cast<int>(std::floor(l.x() / cell)) + kSide / 2, 0, kSide - 1);
    const int iy = std::clamp(static_cast<int>(std::floor(l.y() / cell)) + kSide / 2, 0, kSide - 1);
    sum[static_cast<std::size_t>(ix * kSide + iy)] += e;
    ++count[static_cast<std::size_t>(ix * kSide + iy)];
    ss += e * e;
    ++n;
  }
  if (n <= shape.terms || ss <= 0) return 1.0;
  const double variance = ss / (n - shape.terms);
  double between = 0;
  int cells = 0;
  for (std::size_t k = 0; k < sum.size(); ++k) {
    if (count[k] == 0) continue;
    between += sum[k] * sum[k] / count[k];
    ++cells;
  }
  if (cells < 4) return 1.0;
  const double statistic = between / variance;  // ~ χ² with `cells` degrees of freedom
  // The 99 % point of χ²(C), by Wilson and Hilferty.
  const double h = 2.0 / (9.0 * cells);
  const double limit = cells * std::pow(1.0 - h + 2.326 * std::sqrt(h), 3);
  return statistic > limit ? statistic / cells : 1.0;
}

void validate(const JetNormalOptions& o) {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("estimate_jet_normal: " + what); };
  if (!(std::isfinite(o.start_radius) && o.start_radius > 0)) {
    fail("start_radius must be finite and > 0, got " + std::to_string(o.start_radius));
  }
  if (!(std::isfinite(o.max_radius) && o.max_radius >= o.start_radius)) {
    fail("max_radius must be finite and >= start_radius, got " + std::to_string(o.max_radius));
  }
  if (!(std::isfinite(o.growth) && o.growth > 1.0)) fail("growth must be > 1, got " + std::to_string(o.growth));
  if (!(std::isfinite(o.noise_sigma) && o.noise_sigma >= 0)) {
    fail("noise_sigma must be finite and >= 0, got " + std::to_string(o.noise_sigma));
  }
  if (o.min_points_quadric <= kQuadricTerms || o.min_points_cubic <= kCubicTerms) {
    fail("min_points_quadric must exceed 6 and min_points_cubic 10");
  }
}

}  // namespace

double JetNormal::sigma_rad() const { return std::sqrt(std::max(0.0, 0.5 * slope_mse.trace())); }

JetNormal estimate_jet_normal(const std::vector<Eigen::Vector3d>& points_L, const std::vector<char>& on_sheet,
                              const JetNormalOptions& o) {
  validate(o);
  if (!on_sheet.empty() && on_sheet.size() != points_L.size()) {
    throw std::invalid_argument("estimate_jet_normal: on_sheet has " + std::to_string(on_sheet.size()) +
                                " flags for " + std::to_string(points_L.size()) + " points; expected one per point, or none");
  }
  JetNormal out;
  std::vector<BallPoint> sorted;
  sorted.reserve(points_L.size());
  const double r_max2 = o.max_radius * o.max_radius;
  for (std::size_t k = 0; k < points_L.size(); ++k) {
    const double d2 = points_L[k].squaredNorm();
    if (d2 <= r_max2) sorted.push_back({d2, points_L[k], on_sheet.empty() || on_sheet[k] != 0});
  }
  std::sort(sorted.begin(), sorted.end(), [](const BallPoint& a, const BallPoint& b) { return a.d2 < b.d2; });
  const double scale = o.max_radius;
  // A floor on the residual scale: a fit on few points can come out implausibly thin.
  const double sigma_floor = 0.5 * o.noise_sigma;

  // Which points belong to the sheet, decided outwards from the disc the surface was
  // established on: the points the fit there held, trimmed at 3 robust standard deviations,
  // then each ring gated against the jet of the disc inside it (a point further from it than
  // 3 residual scales is an outlier or another sheet; the scale is held within 1.3 times the
  // sheet's scatter, so a cluster that got in cannot widen the gate for more, while a near
  // twin within the noise is taken whole rather than cut through, which would tilt the jet). Smaller discs are left
  // to the trimmed set: their jets are too noisy to gate with. The discs stop where the jet
  // turns steeply on its rim: a height field no longer describes the surface there.
  std::vector<char> inlier(sorted.size(), 0);
  double last_radius = o.max_radius;
  {
    std::size_t end = 0;
    const double r0 = o.start_radius * o.start_radius;
    while (end < sorted.size() && sorted[end].d2 <= r0) ++end;
    Moments m;
    for (std::size_t i : trimmed_first_disc(sorted, end, scale, sigma_floor)) {
      inlier[i] = 1;
      m.add(sorted[i].l, scale);
    }
    for (double r = o.start_radius; r < o.max_radius;) {
      const Jet q = solve(m, 2, r, scale, sigma_floor);
      const Jet c = solve(m, 3, r, scale, sigma_floor);
      const Jet& shape = c.valid && m.n >= o.min_points_cubic ? c : q;
      if (!shape.valid) return out;
      if (r > o.start_radius && shape.rim_slope() > o.max_rim_slope) {
        last_radius = r / o.growth;
        break;
      }
      r = std::min(r * o.growth, o.max_radius);
      const double band = 2.75 * (o.noise_sigma > 0 ? std::clamp(shape.sigma, o.noise_sigma, 1.3 * o.noise_sigma) : shape.sigma);
      const std::size_t begin = end;
      while (end < sorted.size() && sorted[end].d2 <= r * r) ++end;
      for (std::size_t i = begin; i < end; ++i) {
        const Eigen::Vector3d& l = sorted[i].l;
        if (std::abs(l.z() - shape.height(l.x(), l.y())) > band) continue;
        inlier[i] = 1;
        m.add(l, scale);
      }
    }
  }

  // The discs, each with its quadric and cubic jet, from the one the surface was established
  // on. (Smaller ones, of fewer points and a radius nearer the noise, are not worth comparing
  // with: their spread and their errors-in-variables bias cost more false alarms than the
  // bias they would catch.)
  const double first = std::min(o.start_radius, last_radius);
  std::vector<double> radii;
  for (double r = first; r < last_radius * (1.0 - 1e-9); r *= o.growth) radii.push_back(r);
  radii.push_back(last_radius);
  std::vector<Moments> moments;
  std::vector<Jet> quadric, cubic;
  Moments m;
  std::size_t next = 0;
  for (const double r : radii) {
    for (; next < sorted.size() && sorted[next].d2 <= r * r; ++next) {
      if (inlier[next]) m.add(sorted[next].l, scale);
    }
    Jet q = solve(m, 2, r, scale, sigma_floor);
    Jet c = solve(m, 3, r, scale, sigma_floor);
    q.valid = q.valid && m.n >= o.min_points_quadric;
    c.valid = c.valid && m.n >= o.min_points_cubic;
    // Correlated errors: the variances the tests and the comparison below rest on, from the
    // residuals' own correlation (the cubic's where it is fitted: a quadric's residuals carry
    // the cubic terms' pattern, which is not noise).
    if (q.valid) {
      const double f = correlation_inflation(sorted, inlier, next, c.valid ? c : q);
      for (Jet* jet : {&q, &c}) {
        jet->coeffs_cov *= f;
        jet->slope_cov *= f;
      }
    }
    moments.push_back(m);
    quadric.push_back(q);
    cubic.push_back(c);
  }
  if (std::none_of(quadric.begin(), quadric.end(), [](const Jet& q) { return q.valid; })) return out;

  const auto take = [&](const Jet& jet, const Eigen::Matrix2d& mse) {
    out.valid = true;
    out.slope = jet.slope;
    out.slope_mse = mse;
    out.radius = jet.radius;
    out.order = jet.order;
    out.points = jet.points;
    return out;
  };
  // The cubic reference: Lepski's radius over the cubic jets, and whether its cubic terms
  // are there at all.
  const int k3 = lepski(cubic, o.agreement);
  const Jet* reference = k3 >= 0 ? &cubic[static_cast<std::size_t>(k3)] : nullptr;
  const Eigen::Vector4d c3 = reference ? Eigen::Vector4d(reference->coeffs.tail<4>()) : Eigen::Vector4d::Zero();
  const Eigen::Matrix4d c3_cov = reference ? Eigen::Matrix4d(reference->coeffs_cov.bottomRightCorner<4, 4>()) : Eigen::Matrix4d::Zero();
  // Significant, and beyond the sheet's scatter: where the quadric on the reference's disc
  // already fits within the scatter the sheet was established with, terms that are
  // significant only by the number of points are as likely the mapped cloud's own
  // correlated error (a map bends by a millimetre or two over a few centimetres) as the
  // surface, and a cubic would follow them at 2.5 times the quadric's noise.
  const bool cubic_terms_matter = reference && c3.dot(c3_cov.ldlt().solve(c3)) > o.cubic_significance &&
                                  quadric[static_cast<std::size_t>(k3)].sigma > o.noise_sigma;
  // The mean squared error of the quadric on disc k: its noise, and its bias from the cubic
  // terms. For least squares over the disc's own points the quadric's coefficients shift by
  // A₂₂⁻¹ A₂₃ c₃ (A the normal matrix, split into quadric and cubic terms); the bias
  // estimate's own noise is taken off its square, so a bias lost in the noise counts as none.
  const auto quadric_mse = [&](std::size_t k) -> Eigen::Matrix2d {
    const Jet& q = quadric[k];
    if (!reference) return q.slope_cov;
    const Mat10 A = moments[k].A.selfadjointView<Eigen::Lower>();
    const Eigen::Matrix<double, 6, 4> shift = A.topLeftCorner<6, 6>().ldlt().solve(A.topRightCorner<6, 4>());
    const Eigen::Matrix<double, 2, 4> to_slope = shift.middleRows<2>(1) / scale;
    const Eigen::Vector2d bias = to_slope * c3;
    const double noise = (to_slope * c3_cov * to_slope.transpose()).trace();
    const double b2 = bias.squaredNorm();
    const Eigen::Vector2d debiased = (b2 > noise ? std::sqrt(1.0 - noise / b2) : 0.0) * bias;
    return q.slope_cov + debiased * debiased.transpose();
  };
  // The least error wins: among the quadrics up to Lepski's radius for them, and the cubic
  // reference if its cubic terms are there at all (otherwise its extra noise buys nothing).
  const int k2 = lepski(quadric, o.agreement);
  const Jet* best = nullptr;
  Eigen::Matrix2d best_mse = Eigen::Matrix2d::Zero();
  if (cubic_terms_matter) {
    best = reference;
    best_mse = reference->slope_cov;
  }
  for (std::size_t k = 0; k <= static_cast<std::size_t>(k2); ++k) {
    if (!quadric[k].valid) continue;
    const Eigen::Matrix2d mse = quadric_mse(k);
    if (!best || mse.trace() < best_mse.trace()) {
      best = &quadric[k];
      best_mse = mse;
    }
  }
  return take(*best, best_mse);
}

}  // namespace vbic::planning::detail
