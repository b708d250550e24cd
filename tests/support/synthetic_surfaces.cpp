#include "synthetic_surfaces.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vbic::testing {
namespace {

constexpr double kPi = std::numbers::pi;

double uniform(std::mt19937_64& rng, double a, double b) {
  return std::uniform_real_distribution<double>(a, b)(rng);
}

Eigen::Vector3d facing(const Eigen::Vector3d& n, const Eigen::Vector3d& d) { return n.dot(d) > 0 ? -n : n; }

// Roots of a t² + b t + c = 0 in increasing order.
std::vector<double> quadratic_roots(double a, double b, double c) {
  if (std::abs(a) < 1e-14) {
    if (std::abs(b) < 1e-14) return {};
    return {-c / b};
  }
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return {};
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  std::vector<double> r{q / a, std::abs(q) > 0 ? c / q : q / a};
  std::sort(r.begin(), r.end());
  return r;
}

class Board final : public Surface {
 public:
  Board(double side, double tilt_deg, double hole) : side_(side), tilt_(tilt_deg), hole_(hole),
      R_(Eigen::AngleAxisd(tilt_deg * kPi / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix()) {}
  std::string name() const override {
    if (hole_ > 0) return "board_with_hole";
    return tilt_ == 0 ? std::string("plane") : "board_tilted_" + std::to_string(static_cast<int>(tilt_));
  }
  Eigen::Vector3d sample(std::mt19937_64& rng, Eigen::Vector3d& normal, double& u) const override {
    for (;;) {
      const double x = uniform(rng, -side_ / 2, side_ / 2);
      const double y = uniform(rng, -side_ / 2, side_ / 2);
      if (x * x + y * y < hole_ * hole_) continue;
      normal = R_.col(2);
      u = x / side_ + 0.5;
      return R_ * Eigen::Vector3d(x, y, 0);
    }
  }
  std::optional<RayHit> intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const override {
    const Eigen::Vector3d n = R_.col(2);
    const double dn = d.dot(n);
    if (std::abs(dn) < 1e-12) return std::nullopt;
    const double t = -o.dot(n) / dn;
    if (t <= 0) return std::nullopt;
    const Eigen::Vector3d l = R_.transpose() * (o + t * d);
    if (std::abs(l.x()) > side_ / 2 || std::abs(l.y()) > side_ / 2) return std::nullopt;
    if (l.x() * l.x() + l.y() * l.y() < hole_ * hole_) return std::nullopt;
    return RayHit{t, facing(n, d)};
  }
  Eigen::Vector3d view_origin() const override { return {0, 0, 0.6}; }
  Eigen::Vector3d view_direction() const override { return {0, 0, -1}; }
  double safe_radius() const override { return 0.4 * side_ * std::cos(tilt_ * kPi / 180.0); }
  geometry::Bounds3 bounds() const override {
    const Eigen::Vector3d e = (R_.cwiseAbs() * Eigen::Vector3d(side_ / 2, side_ / 2, 0));
    return {-e, e};
  }

 private:
  double side_, tilt_, hole_;
  Eigen::Matrix3d R_;
};

class HalfCylinder final : public Surface {
 public:
  HalfCylinder(double r, double length, bool full) : r_(r), l_(length), full_(full) {}
  std::string name() const override { return full_ ? "full_cylinder" : "half_cylinder"; }
  Eigen::Vector3d sample(std::mt19937_64& rng, Eigen::Vector3d& normal, double& u) const override {
    const double span = full_ ? kPi : kPi / 2;
    const double a = uniform(rng, -span, span);
    const double y = uniform(rng, -l_ / 2, l_ / 2);
    normal = Eigen::Vector3d(std::sin(a), 0, std::cos(a));
    u = y / l_ + 0.5;
    return Eigen::Vector3d(r_ * std::sin(a), y, r_ * std::cos(a));
  }
  std::optional<RayHit> intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const override {
    const double a = d.x() * d.x() + d.z() * d.z();
    const double b = 2 * (o.x() * d.x() + o.z() * d.z());
    const double c = o.x() * o.x() + o.z() * o.z() - r_ * r_;
    for (double t : quadratic_roots(a, b, c)) {
      if (t <= 0) continue;
      const Eigen::Vector3d p = o + t * d;
      if (std::abs(p.y()) > l_ / 2 || (!full_ && p.z() < 0)) continue;
      return RayHit{t, facing(Eigen::Vector3d(p.x(), 0, p.z()) / r_, d)};
    }
    return std::nullopt;
  }
  Eigen::Vector3d view_origin() const override { return {0, 0, r_ + 0.3}; }
  Eigen::Vector3d view_direction() const override { return {0, 0, -1}; }
  double safe_radius() const override { return std::min(0.8 * r_ * std::sin(55.0 * kPi / 180.0), 0.4 * l_); }
  geometry::Bounds3 bounds() const override {
    return {Eigen::Vector3d(-r_, -l_ / 2, full_ ? -r_ : 0), Eigen::Vector3d(r_, l_ / 2, r_)};
  }

 private:
  double r_, l_;
  bool full_;
};

class Saddle final : public Surface {
 public:
  Saddle(double side, double R) : s_(side), R_(R) {}
  std::string name() const override { return "saddle"; }
  Eigen::Vector3d sample(std::mt19937_64& rng, Eigen::Vector3d& normal, double& u) const override {
    const double h = s_ / 2;
    const double wmax = std::sqrt(1 + 2 * (h / R_) * (h / R_));
    for (;;) {
      const double x = uniform(rng, -h, h);
      const double y = uniform(rng, -h, h);
      const Eigen::Vector3d g(-x / R_, y / R_, 1.0);
      if (uniform(rng, 0, wmax) > g.norm()) continue;  // uniform by area, not by (x, y)
      normal = g.normalized();
      u = x / s_ + 0.5;
      return {x, y, (x * x - y * y) / (2 * R_)};
    }
  }
  std::optional<RayHit> intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const override {
    const double a = (d.x() * d.x() - d.y() * d.y()) / (2 * R_);
    const double b = (o.x() * d.x() - o.y() * d.y()) / R_ - d.z();
    const double c = (o.x() * o.x() - o.y() * o.y()) / (2 * R_) - o.z();
    for (double t : quadratic_roots(a, b, c)) {
      if (t <= 0) continue;
      const Eigen::Vector3d p = o + t * d;
      if (std::abs(p.x()) > s_ / 2 || std::abs(p.y()) > s_ / 2) continue;
      return RayHit{t, facing(Eigen::Vector3d(-p.x() / R_, p.y() / R_, 1).normalized(), d)};
    }
    return std::nullopt;
  }
  Eigen::Vector3d view_origin() const override { return {0, 0, 0.5}; }
  Eigen::Vector3d view_direction() const override { return {0, 0, -1}; }
  double safe_radius() const override { return 0.4 * s_; }
  geometry::Bounds3 bounds() const override {
    const double h = s_ / 2, zmax = h * h / (2 * R_);
    return {Eigen::Vector3d(-h, -h, -zmax), Eigen::Vector3d(h, h, zmax)};
  }

 private:
  double s_, R_;
};

class Sphere final : public Surface {
 public:
  explicit Sphere(double r) : r_(r) {}
  std::string name() const override { return "sphere"; }
  Eigen::Vector3d sample(std::mt19937_64& rng, Eigen::Vector3d& normal, double& u) const override {
    const double z = uniform(rng, -1, 1);
    const double a = uniform(rng, -kPi, kPi);
    const double s = std::sqrt(1 - z * z);
    normal = Eigen::Vector3d(s * std::cos(a), s * std::sin(a), z);
    u = 0.5 * (normal.x() + 1);
    return r_ * normal;
  }
  std::optional<RayHit> intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const override {
    for (double t : quadratic_roots(1.0, 2 * o.dot(d), o.squaredNorm() - r_ * r_)) {
      if (t > 0) return RayHit{t, facing((o + t * d) / r_, d)};
    }
    return std::nullopt;
  }
  Eigen::Vector3d view_origin() const override { return {0, 0, r_ + 0.3}; }
  Eigen::Vector3d view_direction() const override { return {0, 0, -1}; }
  double safe_radius() const override { return 0.75 * r_; }
  geometry::Bounds3 bounds() const override { return {Eigen::Vector3d::Constant(-r_), Eigen::Vector3d::Constant(r_)}; }

 private:
  double r_;
};

class ThinPlate final : public Surface {
 public:
  ThinPlate(double side, double gap) : s_(side), gap_(gap) {}
  std::string name() const override { return "thin_plate"; }
  Eigen::Vector3d sample(std::mt19937_64& rng, Eigen::Vector3d& normal, double& u) const override {
    const double x = uniform(rng, -s_ / 2, s_ / 2);
    const double y = uniform(rng, -s_ / 2, s_ / 2);
    const bool top = uniform(rng, 0, 1) < 0.5;
    normal = Eigen::Vector3d(0, 0, top ? 1 : -1);
    u = x / s_ + 0.5;
    return {x, y, top ? 0.0 : -gap_};
  }
  std::optional<RayHit> intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const override {
    std::optional<RayHit> best;
    for (double z0 : {0.0, -gap_}) {
      if (std::abs(d.z()) < 1e-12) continue;
      const double t = (z0 - o.z()) / d.z();
      const Eigen::Vector3d p = o + t * d;
      if (t <= 0 || std::abs(p.x()) > s_ / 2 || std::abs(p.y()) > s_ / 2) continue;
      if (!best || t < best->t) best = RayHit{t, facing(Eigen::Vector3d::UnitZ(), d)};
    }
    return best;
  }
  Eigen::Vector3d view_origin() const override { return {0, 0, 0.5}; }
  Eigen::Vector3d view_direction() const override { return {0, 0, -1}; }
  double safe_radius() const override { return 0.4 * s_; }
  geometry::Bounds3 bounds() const override {
    return {Eigen::Vector3d(-s_ / 2, -s_ / 2, -gap_), Eigen::Vector3d(s_ / 2, s_ / 2, 0)};
  }

 private:
  double s_, gap_;
};

// A height field z = h(x, y) over a square of side `side` centred at the origin, seen from +z.
// Sampled uniformly by area (rejection on √(1 + |∇h|²)); a ray's first crossing is bracketed
// by steps much shorter than the field's features and refined by bisection.
class HeightField : public Surface {
 public:
  HeightField(double side, double zmax, double slope_max) : s_(side), zmax_(zmax), gmax_(slope_max) {}
  virtual double h(double x, double y) const = 0;
  virtual Eigen::Vector2d grad(double x, double y) const = 0;
  virtual double feature_length() const = 0;  // bracketing step scale
  Eigen::Vector3d sample(std::mt19937_64& rng, Eigen::Vector3d& normal, double& u) const override {
    const double half = s_ / 2, wmax = std::sqrt(1 + gmax_ * gmax_);
    for (;;) {
      const double x = uniform(rng, -half, half);
      const double y = uniform(rng, -half, half);
      const Eigen::Vector2d g = grad(x, y);
      const Eigen::Vector3d n(-g.x(), -g.y(), 1.0);
      if (uniform(rng, 0, wmax) > n.norm()) continue;
      normal = n.normalized();
      u = x / s_ + 0.5;
      return {x, y, h(x, y)};
    }
  }
  std::optional<RayHit> intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const override {
    // f(t) = z(t) − h(x(t), y(t)) > 0 above the sheet; the box [−zmax, zmax] bounds t.
    const auto f = [&](double t) {
      const Eigen::Vector3d p = o + t * d;
      return p.z() - h(p.x(), p.y());
    };
    const auto inside = [&](double t) {
      const Eigen::Vector3d p = o + t * d;
      return std::abs(p.x()) <= s_ / 2 && std::abs(p.y()) <= s_ / 2;
    };
    if (std::abs(d.z()) < 1e-12) return std::nullopt;
    double t0 = std::max(0.0, std::min((zmax_ - o.z()) / d.z(), (-zmax_ - o.z()) / d.z()));
    const double t_end = std::max((zmax_ - o.z()) / d.z(), (-zmax_ - o.z()) / d.z());
    const double step = 0.01 * feature_length();
    for (double t1 = t0 + step; t0 < t_end; t0 = t1, t1 += step) {
      if (!(f(t0) > 0 && f(t1) <= 0)) continue;
      double a = t0, b = t1;
      for (int i = 0; i < 80; ++i) {
        const double m = 0.5 * (a + b);
        (f(m) > 0 ? a : b) = m;
      }
      const double t = 0.5 * (a + b);
      if (!inside(t) || t <= 0) return std::nullopt;
      const Eigen::Vector3d p = o + t * d;
      const Eigen::Vector2d g = grad(p.x(), p.y());
      return RayHit{t, facing(Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized(), d)};
    }
    return std::nullopt;
  }
  Eigen::Vector3d view_origin() const override { return {0, 0, 0.5}; }
  Eigen::Vector3d view_direction() const override { return {0, 0, -1}; }
  double safe_radius() const override { return 0.4 * s_; }
  geometry::Bounds3 bounds() const override {
    return {Eigen::Vector3d(-s_ / 2, -s_ / 2, -zmax_), Eigen::Vector3d(s_ / 2, s_ / 2, zmax_)};
  }

 protected:
  double s_, zmax_, gmax_;
};

// Cosine reliefs of crest radius R whose normal swings ±slope: a k = tan φ and a k² = 1/R.
class CosineRelief : public HeightField {
 public:
  double feature_length() const override { return R_; }

 protected:
  CosineRelief(double side, double R, double slope_deg)
      : HeightField(side, amplitude(R, slope_deg), std::tan(slope_deg * kPi / 180.0)), R_(R),
        k_(1.0 / (R * std::tan(slope_deg * kPi / 180.0))), a_(amplitude(R, slope_deg)) {}
  std::string named(const char* kind) const { return kind + std::to_string(static_cast<int>(std::lround(R_ * 1000))) + "mm"; }

  double R_, k_, a_;

 private:
  static double amplitude(double R, double slope_deg) {
    const double g = std::tan(slope_deg * kPi / 180.0);
    return g * g * R;
  }
};

class Ridges final : public CosineRelief {
 public:
  Ridges(double side, double R, double slope_deg) : CosineRelief(side, R, slope_deg) {}
  std::string name() const override { return named("ridges_R"); }
  double h(double x, double) const override { return a_ * std::cos(k_ * x); }
  Eigen::Vector2d grad(double x, double) const override { return {-a_ * k_ * std::sin(k_ * x), 0.0}; }
};

class EggCrate final : public CosineRelief {
 public:
  EggCrate(double side, double R, double slope_deg) : CosineRelief(side, R, slope_deg) {}
  std::string name() const override { return named("egg_crate_R"); }
  double h(double x, double y) const override { return a_ * std::cos(k_ * x) * std::cos(k_ * y); }
  Eigen::Vector2d grad(double x, double y) const override {
    return {-a_ * k_ * std::sin(k_ * x) * std::cos(k_ * y), -a_ * k_ * std::cos(k_ * x) * std::sin(k_ * y)};
  }
};

}  // namespace

std::unique_ptr<Surface> make_board(double side, double tilt_deg, double hole_radius) {
  return std::make_unique<Board>(side, tilt_deg, hole_radius);
}
std::unique_ptr<Surface> make_half_cylinder(double radius, double length) {
  return std::make_unique<HalfCylinder>(radius, length, false);
}
std::unique_ptr<Surface> make_saddle(double side, double curvature_radius) {
  return std::make_unique<Saddle>(side, curvature_radius);
}
std::unique_ptr<Surface> make_full_cylinder(double radius, double length) {
  return std::make_unique<HalfCylinder>(radius, length, true);
}
std::unique_ptr<Surface> make_sphere(double radius) { return std::make_unique<Sphere>(radius); }
std::unique_ptr<Surface> make_thin_plate(double side, double gap) { return std::make_unique<ThinPlate>(side, gap); }

std::unique_ptr<Surface> make_ridges(double side, double crest_radius, double max_slope_deg) {
  return std::make_unique<Ridges>(side, crest_radius, max_slope_deg);
}
std::unique_ptr<Surface> make_egg_crate(double side, double dome_radius, double max_slope_deg) {
  return std::make_unique<EggCrate>(side, dome_radius, max_slope_deg);
}
std::vector<std::unique_ptr<Surface>> standard_surfaces() {
  std::vector<std::unique_ptr<Surface>> s;
  s.push_back(make_board(0.8, 0));
  s.push_back(make_board(0.8, 30));
  s.push_back(make_board(0.8, 60));
  s.push_back(make_half_cylinder(0.3, 0.8));
  s.push_back(make_saddle(0.8, 0.6));
  s.push_back(make_full_cylinder(0.15, 0.8));
  s.push_back(make_sphere(0.25));
  s.push_back(make_thin_plate(0.8, 0.005));
  s.push_back(make_board(0.8, 0, 0.08));
  return s;
}

geometry::PointCloud sample_cloud(const Surface& surface, const CloudOptions& o) {
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  geometry::PointCloud cloud;
  const auto n_uniform = static_cast<std::size_t>(o.uniform_outlier_fraction * static_cast<double>(o.points));
  const auto n_clustered = static_cast<std::size_t>(o.clustered_outlier_fraction * static_cast<double>(o.points));
  const std::size_t n_surface = o.points - n_uniform - n_clustered;
  cloud.points.reserve(o.points);
  Eigen::Vector3d normal;
  double u = 0;
  while (cloud.points.size() < n_surface) {
    const Eigen::Vector3d p = surface.sample(rng, normal, u);
    if (o.density_gradient > 1.0 && uniform(rng, 0, o.density_gradient) > 1.0 + (o.density_gradient - 1.0) * u) continue;
    cloud.points.push_back(p + o.noise_sigma_m * Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  const geometry::Bounds3 b = surface.bounds();
  const Eigen::Vector3d pad = 0.1 * (b.max - b.min) + Eigen::Vector3d::Constant(0.02);
  for (std::size_t k = 0; k < n_uniform; ++k) {
    cloud.points.emplace_back(uniform(rng, b.min.x() - pad.x(), b.max.x() + pad.x()),
                              uniform(rng, b.min.y() - pad.y(), b.max.y() + pad.y()),
                              uniform(rng, b.min.z() - pad.z(), b.max.z() + pad.z()));
  }
  // Clusters of ~200 points, 1-3 cm in front of the side the user looks at, 5 mm wide.
  std::size_t left = n_clustered;
  while (left > 0) {
    Eigen::Vector3d c;
    do {
      c = surface.sample(rng, normal, u);
    } while (normal.dot(surface.view_direction()) > -0.2);
    c += normal * uniform(rng, 0.01, 0.03);
    const std::size_t m = std::min<std::size_t>(left, 200);
    for (std::size_t k = 0; k < m; ++k) cloud.points.push_back(c + 0.005 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    left -= m;
  }
  return cloud;
}

}  // namespace vbic::testing
