#pragma once
/// \file
/// Parametric 2D curves γ_d(θ), θ ∈ [a, b], the user's desired path (Sec. II-B).
///
/// Coordinates are metres in the curve plane (see curve_plane.hpp for its embedding in W).
/// Curves are immutable after construction, so a `const Curve&` may be shared across threads.

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace vbic::planning {

/// A regular parametric curve γ_d : [θ_begin, θ_end] → R² (metres).
///
/// The public `point`/`tangent` are non-virtual (NVI): they check θ once, here, and the
/// implementations only see valid parameters. The factories return `std::unique_ptr<Curve>`
/// rather than a value type because the set of curve kinds is open (polyline, raster, analytic)
/// and callers hold curves polymorphically (the CLI picks the kind at run time).
class Curve {
 public:
  virtual ~Curve() = default;
  Curve(const Curve&) = delete;
  Curve& operator=(const Curve&) = delete;

  /// γ_d(θ), metres. Throws std::invalid_argument when θ is non-finite or outside
  /// [theta_begin, theta_end] by more than 1e-9 of the parameter range (within it, θ is clamped).
  [[nodiscard]] Eigen::Vector2d point(double theta) const;

  /// dγ_d/dθ (metres per unit θ; unit length for arc-length parameterized curves). Same
  /// precondition as `point`. At a polyline vertex this is the derivative of the segment that
  /// starts there (the right derivative); at θ_end, of the last segment.
  [[nodiscard]] Eigen::Vector2d tangent(double theta) const;

  [[nodiscard]] double theta_begin() const { return theta_begin_; }
  [[nodiscard]] double theta_end() const { return theta_end_; }

  /// True when γ_d(θ_end) = γ_d(θ_begin): circle, ellipse, lemniscate, and a polyline whose
  /// last point equals its first. Sampling then does not repeat the end point.
  [[nodiscard]] bool is_closed() const { return closed_; }

  /// Human-readable kind and sizes, e.g. "circle(r=0.2 m)".
  [[nodiscard]] virtual std::string describe() const = 0;

 protected:
  /// Preconditions (checked, always on): finite θ_begin < θ_end.
  Curve(double theta_begin, double theta_end, bool closed);

 private:
  [[nodiscard]] virtual Eigen::Vector2d do_point(double theta) const = 0;
  [[nodiscard]] virtual Eigen::Vector2d do_tangent(double theta) const = 0;
  [[nodiscard]] double checked_theta(double theta) const;

  double theta_begin_;
  double theta_end_;
  bool closed_;
};

/// Straight segment along x centred on the origin: γ(θ) = (θ, 0), θ ∈ [−length/2, length/2].
/// Throws std::invalid_argument unless length is finite, > 0 and at most 1e6 m
/// (geometry::kMaxCoordinate_m; the same holds for all sizes below).
[[nodiscard]] std::unique_ptr<Curve> make_line(double length);

/// Circle centred on the origin, counter-clockwise from (r, 0): γ(θ) = r (cos θ, sin θ),
/// θ ∈ [0, 2π]. Closed.
[[nodiscard]] std::unique_ptr<Curve> make_circle(double radius);

/// Ellipse with semi-axes a (along x) and b (along y): γ(θ) = (a cos θ, b sin θ), θ ∈ [0, 2π].
[[nodiscard]] std::unique_ptr<Curve> make_ellipse(double a, double b);

/// Lemniscate of Bernoulli (x² + y²)² = a² (x² − y²), centred, lobes on the x axis:
/// γ(θ) = a (cos θ, sin θ cos θ) / (1 + sin² θ), θ ∈ [0, 2π]. Closed; crosses itself at the
/// origin (θ = π/2, 3π/2). `a` is the half-width (distance from the centre to a lobe tip).
[[nodiscard]] std::unique_ptr<Curve> make_lemniscate(double a);

/// Boustrophedon raster centred on the origin: `lines` passes along x spanning `width`, at
/// y = −height/2 + i·height/(lines − 1) (one pass at y = 0 when lines = 1), the first from
/// −x to +x, joined at alternating ends by straight connecting segments along y.
/// Arc-length parameterized: θ ∈ [0, lines·width + height] (θ ∈ [0, width] for one line).
/// Throws std::invalid_argument for non-positive/non-finite sizes, or lines outside
/// [1, 1'000'000] (the cap stops a typo from allocating gigabytes).
[[nodiscard]] std::unique_ptr<Curve> make_raster(double width, double height, int lines);

/// Polyline through `points` (metres), arc-length parameterized: θ ∈ [0, total length].
/// Throws std::invalid_argument for fewer than 2 points, a coordinate that is not finite or
/// beyond ±1e6 m (geometry::kMaxCoordinate_m), or two consecutive equal points (zero-length
/// segment); the message gives the index.
[[nodiscard]] std::unique_ptr<Curve> make_polyline(std::vector<Eigen::Vector2d> points);

}  // namespace vbic::planning
