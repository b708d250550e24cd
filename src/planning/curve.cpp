#include "vbic/planning/curve.hpp"

#include "vbic/geometry/point_cloud.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace vbic::planning {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
/// Segments shorter than this count as a repeated point (a picometre: far below any scan).
constexpr double kMinSegmentLength = 1e-12;
constexpr int kMaxRasterLines = 1'000'000;  // guards against a typo allocating gigabytes

std::string num(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

// Sizes up to the bound on coordinates (geometry::kMaxCoordinate_m): a curve drawn in the
// world fits in it, and lengths and speeds computed from it stay far from overflow (a circle
// of radius 1e300 has an infinite length; a polyline through 1e200 an infinite segment).
void require_size(const char* curve, const char* name, double value) {
  if (!std::isfinite(value) || value <= 0.0 || value > geometry::kMaxCoordinate_m) {
    throw std::invalid_argument(std::string(curve) + ": expected " + name +
                                " to be a finite number > 0 and at most 1e6 (metres), got " + num(value));
  }
}

class LineCurve final : public Curve {
 public:
  explicit LineCurve(double length) : Curve(-0.5 * length, 0.5 * length, false), length_(length) {}
  std::string describe() const override { return "line(length=" + num(length_) + " m)"; }

 private:
  Eigen::Vector2d do_point(double theta) const override { return {theta, 0.0}; }
  Eigen::Vector2d do_tangent(double /*theta*/) const override { return {1.0, 0.0}; }
  double length_;
};

/// Circle when a = b; described as such so the CLI echoes what the user asked for.
class EllipseCurve final : public Curve {
 public:
  EllipseCurve(double a, double b, bool is_circle)
      : Curve(0.0, kTwoPi, true), a_(a), b_(b), is_circle_(is_circle) {}
  std::string describe() const override {
    return is_circle_ ? "circle(r=" + num(a_) + " m)"
                      : "ellipse(a=" + num(a_) + " m, b=" + num(b_) + " m)";
  }

 private:
  Eigen::Vector2d do_point(double t) const override { return {a_ * std::cos(t), b_ * std::sin(t)}; }
  Eigen::Vector2d do_tangent(double t) const override {
    return {-a_ * std::sin(t), b_ * std::cos(t)};
  }
  double a_;
  double b_;
  bool is_circle_;
};

class LemniscateCurve final : public Curve {
 public:
  explicit LemniscateCurve(double a) : Curve(0.0, kTwoPi, true), a_(a) {}
  std::string describe() const override { return "lemniscate(a=" + num(a_) + " m)"; }

 private:
  Eigen::Vector2d do_point(double t) const override {
    const double s = std::sin(t);
    const double c = std::cos(t);
    const double d = 1.0 + s * s;
    return {a_ * c / d, a_ * s * c / d};
  }
  // Quotient rule on x = a c / d, y = a s c / d with d = 1 + s², d' = 2 s c.
  Eigen::Vector2d do_tangent(double t) const override {
    const double s = std::sin(t);
    const double c = std::cos(t);
    const double d = 1.0 + s * s;
    const double dd = 2.0 * s * c;
    const double dx = (-s * d - c * dd) / (d * d);
    const double dy = ((c * c - s * s) * d - s * c * dd) / (d * d);
    return {a_ * dx, a_ * dy};
  }
  double a_;
};

/// Arc-length parameterized polyline; `label` is its description (raster or polyline).
class PolylineCurve final : public Curve {
 public:
  PolylineCurve(std::vector<Eigen::Vector2d> vertices, std::vector<double> cumulative,
                std::string label)
      : Curve(0.0, cumulative.back(), vertices.front() == vertices.back()),
        vertices_(std::move(vertices)),
        cumulative_(std::move(cumulative)),
        label_(std::move(label)) {}
  std::string describe() const override { return label_; }

 private:
  /// Index i of the segment [s_i, s_i+1) holding θ; the last segment for θ = θ_end.
  std::size_t segment(double theta) const {
    const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), theta);
    const auto i = static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - cumulative_.begin(), 1));
    return std::min(i, cumulative_.size() - 1) - 1;
  }
  Eigen::Vector2d do_point(double theta) const override {
    const std::size_t i = segment(theta);
    const double length = cumulative_[i + 1] - cumulative_[i];
    const double u = std::clamp((theta - cumulative_[i]) / length, 0.0, 1.0);
    return vertices_[i] + u * (vertices_[i + 1] - vertices_[i]);
  }
  Eigen::Vector2d do_tangent(double theta) const override {
    const std::size_t i = segment(theta);
    return (vertices_[i + 1] - vertices_[i]) / (cumulative_[i + 1] - cumulative_[i]);
  }
  std::vector<Eigen::Vector2d> vertices_;
  std::vector<double> cumulative_;  // s_i at vertex i, s_0 = 0
  std::string label_;
};

std::unique_ptr<Curve> polyline_from(std::vector<Eigen::Vector2d> points, std::string label) {
  if (points.size() < 2) {
    throw std::invalid_argument("polyline: expected at least 2 points, got " +
                                std::to_string(points.size()));
  }
  std::vector<double> cumulative(points.size(), 0.0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw std::invalid_argument("polyline: expected finite coordinates, got point " +
                                  std::to_string(i) + " = (" + num(points[i].x()) + ", " +
                                  num(points[i].y()) + ")");
    }
    if (points[i].cwiseAbs().maxCoeff() > geometry::kMaxCoordinate_m) {
      throw std::invalid_argument("polyline: expected coordinates within ±1e6 m, got point " +
                                  std::to_string(i) + " = (" + num(points[i].x()) + ", " +
                                  num(points[i].y()) + ")");
    }
    if (i == 0) continue;
    const double length = (points[i] - points[i - 1]).norm();
    if (length <= kMinSegmentLength) {
      throw std::invalid_argument("polyline: expected consecutive points to differ, got point " +
                                  std::to_string(i) + " equal to point " + std::to_string(i - 1));
    }
    cumulative[i] = cumulative[i - 1] + length;
  }
  return std::make_unique<PolylineCurve>(std::move(points), std::move(cumulative),
                                         std::move(label));
}

}  // namespace

Curve::Curve(double theta_begin, double theta_end, bool closed)
    : theta_begin_(theta_begin), theta_end_(theta_end), closed_(closed) {
  if (!(std::isfinite(theta_begin) && std::isfinite(theta_end) && theta_begin < theta_end)) {
    throw std::logic_error("Curve: invariant violated, expected finite theta_begin < theta_end");
  }
}

double Curve::checked_theta(double theta) const {
  const double slack = 1e-9 * (theta_end_ - theta_begin_);
  if (!std::isfinite(theta) || theta < theta_begin_ - slack || theta > theta_end_ + slack) {
    throw std::invalid_argument(describe() + ": expected theta in [" + num(theta_begin_) + ", " +
                                num(theta_end_) + "], got " + num(theta));
  }
  return std::clamp(theta, theta_begin_, theta_end_);
}

Eigen::Vector2d Curve::point(double theta) const { return do_point(checked_theta(theta)); }
Eigen::Vector2d Curve::tangent(double theta) const { return do_tangent(checked_theta(theta)); }

std::unique_ptr<Curve> make_line(double length) {
  require_size("line", "length", length);
  return std::make_unique<LineCurve>(length);
}

std::unique_ptr<Curve> make_circle(double radius) {
  require_size("circle", "radius", radius);
  return std::make_unique<EllipseCurve>(radius, radius, true);
}

std::unique_ptr<Curve> make_ellipse(double a, double b) {
  require_size("ellipse", "semi-axis a", a);
  require_size("ellipse", "semi-axis b", b);
  return std::make_unique<EllipseCurve>(a, b, false);
}

std::unique_ptr<Curve> make_lemniscate(double a) {
  require_size("lemniscate", "a", a);
  return std::make_unique<LemniscateCurve>(a);
}

std::unique_ptr<Curve> make_raster(double width, double height, int lines) {
  require_size("raster", "width", width);
  require_size("raster", "height", height);
  if (lines < 1 || lines > kMaxRasterLines) {
    throw std::invalid_argument("raster: expected 1 <= lines <= " +
                                std::to_string(kMaxRasterLines) + ", got " + std::to_string(lines));
  }
  std::vector<Eigen::Vector2d> vertices;
  vertices.reserve(2 * static_cast<std::size_t>(lines));
  const double half_w = 0.5 * width;
  for (int i = 0; i < lines; ++i) {
    const double y = lines == 1 ? 0.0 : -0.5 * height + height * i / (lines - 1);
    const double dir = (i % 2 == 0) ? 1.0 : -1.0;  // boustrophedon: alternate pass direction
    vertices.emplace_back(-dir * half_w, y);
    vertices.emplace_back(dir * half_w, y);
  }
  return polyline_from(std::move(vertices), "raster(width=" + num(width) + " m, height=" +
                                                num(height) + " m, lines=" +
                                                std::to_string(lines) + ")");
}

std::unique_ptr<Curve> make_polyline(std::vector<Eigen::Vector2d> points) {
  const std::string label = "polyline(" + std::to_string(points.size()) + " points)";
  return polyline_from(std::move(points), label);
}

}  // namespace vbic::planning
