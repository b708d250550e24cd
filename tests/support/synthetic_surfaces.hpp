#pragma once
// Analytic surfaces with exact ray crossings and normals: the ground truth the planner's tests,
// benchmarks and accuracy tools measure against. Points are sampled uniformly by area, with
// optional Gaussian noise, a density gradient, and outliers (uniform, or clustered in front).

#include "vbic/geometry/point_cloud.hpp"

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace vbic::testing {

struct RayHit {
  double t = 0;                 // along the unit direction from the origin
  Eigen::Vector3d normal;       // unit, facing the ray (normal · d < 0)
};

class Surface {
 public:
  virtual ~Surface() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  /// A point uniformly distributed by area, with its outward normal; `u` ∈ [0, 1] is a
  /// coordinate across the surface used for density gradients.
  virtual Eigen::Vector3d sample(std::mt19937_64& rng, Eigen::Vector3d& normal, double& u) const = 0;
  /// First crossing of the ray o + t d (d unit, t > 0), if any.
  [[nodiscard]] virtual std::optional<RayHit> intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const = 0;
  /// Where a user would stand: the curve plane's origin and the projection direction.
  [[nodiscard]] virtual Eigen::Vector3d view_origin() const = 0;
  [[nodiscard]] virtual Eigen::Vector3d view_direction() const = 0;
  /// Radius (in the curve plane) inside which rays hit the surface well away from any edge.
  [[nodiscard]] virtual double safe_radius() const = 0;
  [[nodiscard]] virtual geometry::Bounds3 bounds() const = 0;
};

/// Square board of side `side` (m) centred at the origin, tilted by `tilt_deg` about x,
/// optionally with a circular hole of radius `hole_radius` at its centre.
std::unique_ptr<Surface> make_board(double side, double tilt_deg, double hole_radius = 0);
/// Half-cylinder panel: radius r, axis along y (length), the half with z >= 0.
std::unique_ptr<Surface> make_half_cylinder(double radius, double length);
/// Saddle z = (x² − y²) / (2 R) over a square of side `side`.
std::unique_ptr<Surface> make_saddle(double side, double curvature_radius);
/// Closed tube (a pipe): radius r, axis along y, its back side present.
std::unique_ptr<Surface> make_full_cylinder(double radius, double length);
/// Whole sphere of radius r.
std::unique_ptr<Surface> make_sphere(double radius);
/// Two parallel square faces `gap` apart (a thin plate seen from one side).
std::unique_ptr<Surface> make_thin_plate(double side, double gap);

/// Corrugated sheet z = a cos(2π x / λ) over a square of side `side`, its crests and troughs
/// of radius of curvature `crest_radius`, its normal swinging ±`max_slope_deg` about z
/// (a = tan φ / k, k = 1 / (R tan φ)): sharp curvature.
std::unique_ptr<Surface> make_ridges(double side, double crest_radius, double max_slope_deg);
/// Egg crate z = a cos(k x) cos(k y) over a square of side `side`: domes, bowls and saddles,
/// curvature radius `dome_radius` at the domes (a k² = 1/R), normal up to `max_slope_deg`.
std::unique_ptr<Surface> make_egg_crate(double side, double dome_radius, double max_slope_deg);

/// The standard set the issue names: plane, boards tilted 30° and 60°, half-cylinder, saddle,
/// full cylinder, sphere, thin plate (5 mm), board with a hole.
std::vector<std::unique_ptr<Surface>> standard_surfaces();

struct CloudOptions {
  std::size_t points = 100'000;
  double noise_sigma_m = 0.0;
  double density_gradient = 1.0;        // ratio of densest to sparsest, across u
  double uniform_outlier_fraction = 0.0;
  double clustered_outlier_fraction = 0.0;
  std::uint64_t seed = 1;
};

geometry::PointCloud sample_cloud(const Surface& surface, const CloudOptions& options);

}  // namespace vbic::testing
