#include "vbic/planning/curve_sampling.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace vbic::planning {
namespace {

std::string num(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

// 5-point Gauss–Legendre on [−1, 1]: exact for polynomials of degree 9, so a smooth speed
// ‖γ'‖ converges like h^10 and a constant one (arc-length polylines) is exact.
constexpr std::array<double, 5> kNodes = {0.0, -0.5384693101056831, 0.5384693101056831,
                                          -0.9061798459386640, 0.9061798459386640};
constexpr std::array<double, 5> kWeights = {0.5688888888888889, 0.4786286704993665,
                                            0.4786286704993665, 0.2369268850561891,
                                            0.2369268850561891};

double gauss_length(const Curve& curve, double t0, double t1) {
  const double half = 0.5 * (t1 - t0);
  const double mid = 0.5 * (t0 + t1);
  double sum = 0.0;
  for (std::size_t i = 0; i < kNodes.size(); ++i) {
    sum += kWeights[i] * curve.tangent(mid + half * kNodes[i]).norm();
  }
  return half * sum;
}

/// Cumulative arc length S_j at θ_j on a uniform θ grid, refined until the total settles.
class ArcLengthTable {
 public:
  explicit ArcLengthTable(const Curve& curve) : curve_(curve) {
    constexpr int kMaxCells = 1 << 17;
    double previous = -1.0;
    for (int cells = 64; cells <= kMaxCells; cells *= 2) {
      build(cells);
      if (std::abs(total() - previous) <= 1e-13 * total()) break;
      previous = total();
    }
  }

  [[nodiscard]] double total() const { return s_.back(); }

  /// θ with S(θ) = s: Newton on the cell holding s (S' = ‖γ'‖ > 0), kept inside it by bisection.
  [[nodiscard]] double theta_at(double s) const {
    if (s <= 0.0) return theta_.front();
    if (s >= total()) return theta_.back();
    const auto it = std::upper_bound(s_.begin(), s_.end(), s);
    const auto j = static_cast<std::size_t>(it - s_.begin()) - 1;
    double lo = theta_[j];
    double hi = theta_[j + 1];
    double t = lo + (hi - lo) * (s - s_[j]) / (s_[j + 1] - s_[j]);
    for (int iter = 0; iter < 60; ++iter) {
      const double f = s_[j] + gauss_length(curve_, theta_[j], t) - s;
      if (std::abs(f) <= 1e-15 * total()) break;
      (f > 0.0 ? hi : lo) = t;
      const double speed = curve_.tangent(t).norm();
      double next = speed > 0.0 ? t - f / speed : 0.5 * (lo + hi);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      if (next == t) break;
      t = next;
    }
    return t;
  }

 private:
  void build(int cells) {
    theta_.assign(static_cast<std::size_t>(cells) + 1, 0.0);
    s_.assign(theta_.size(), 0.0);
    const double a = curve_.theta_begin();
    const double b = curve_.theta_end();
    for (int j = 0; j <= cells; ++j) {
      theta_[static_cast<std::size_t>(j)] = j == cells ? b : a + (b - a) * j / cells;
    }
    for (std::size_t j = 1; j < theta_.size(); ++j) {
      s_[j] = s_[j - 1] + gauss_length(curve_, theta_[j - 1], theta_[j]);
    }
  }

  const Curve& curve_;
  std::vector<double> theta_;
  std::vector<double> s_;
};

}  // namespace

std::vector<CurveSample> sample_by_count(const Curve& curve, int count) {
  if (count < 2 || count > kMaxCurveSamples) {
    throw std::invalid_argument("sample_by_count: expected 2 <= count <= " +
                                std::to_string(kMaxCurveSamples) + ", got " +
                                std::to_string(count));
  }
  const double a = curve.theta_begin();
  const double b = curve.theta_end();
  const int intervals = curve.is_closed() ? count : count - 1;
  std::vector<CurveSample> samples(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    const double theta = (k == intervals) ? b : a + (b - a) * k / intervals;
    samples[static_cast<std::size_t>(k)] = {theta, curve.point(theta)};
  }
  return samples;
}

std::vector<CurveSample> sample_by_spacing(const Curve& curve, double spacing_m) {
  if (!std::isfinite(spacing_m) || spacing_m <= 0.0) {
    throw std::invalid_argument(
        "sample_by_spacing: expected a finite spacing > 0 (metres), got " +
        num(spacing_m));
  }
  const ArcLengthTable table(curve);
  const double length = table.total();
  // The 1e-12 slack keeps L/spacing = 10 (up to rounding) at 10 intervals, not 11.
  const double ratio = std::ceil(length / spacing_m * (1.0 - 1e-12));
  const bool closed = curve.is_closed();
  if (!(ratio + (closed ? 0.0 : 1.0) <= static_cast<double>(kMaxCurveSamples))) {
    throw std::invalid_argument("sample_by_spacing: spacing " + num(spacing_m) +
                                " m on a curve of length " + num(length) +
                                " m needs more than the cap of " +
                                std::to_string(kMaxCurveSamples) + " samples");
  }
  const int intervals = std::max(static_cast<int>(ratio), closed ? 2 : 1);
  const int count = closed ? intervals : intervals + 1;
  std::vector<CurveSample> samples(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    const double theta = (k == intervals) ? curve.theta_end()
                                          : table.theta_at(length * k / intervals);
    samples[static_cast<std::size_t>(k)] = {theta, curve.point(theta)};
  }
  return samples;
}

double curve_length(const Curve& curve) { return ArcLengthTable(curve).total(); }

}  // namespace vbic::planning
