#pragma once
// Internal: a robust local fit of the surface near a footpoint, as a mixture model.
//
// Points are given in a local frame L (origin near the expected footpoint, z along the rough
// surface normal, pointing towards the side the ray comes from). Each surface layer is a
// quadric height field z = h(x, y) with Gaussian scatter; a uniform background over the ball
// absorbs outliers. Expectation-maximisation fits one layer, and two when the residuals show
// a second sheet (the far face of a thin plate, or a cluster of outliers in front of it).
// The second-order terms make the crossing and the normal unbiased on curved surfaces and
// under a density gradient, where a tangent plane fitted around an off-centre centroid is not.

#include <Eigen/Core>

#include <vector>

namespace vbic::planning::detail {

struct SurfaceLayer {
  Eigen::Matrix<double, 6, 1> coeffs = Eigen::Matrix<double, 6, 1>::Zero();  // h in units of x/r
  double sigma = 0;   // normal scatter, metres
  double weight = 0;  // mixture weight
  std::vector<double> responsibility;  // per point

  /// Height h(x, y) and its gradient, at a point of the local frame (metres).
  [[nodiscard]] double height(double x, double y, double radius) const;
  [[nodiscard]] Eigen::Vector2d gradient(double x, double y, double radius) const;
};

struct LayeredFit {
  bool valid = false;
  double radius = 0;              // ball radius the fit used (metres)
  bool ambiguous = false;         // a second sheet is likely but not established: more points would tell
  std::vector<SurfaceLayer> layers;  // one or two, ordered front (largest height at 0) first
};

struct LayeredFitOptions {
  int max_em_iterations = 15;
  int max_model_points = 200;  // the mixture is fitted on at most this many points
  bool allow_second_layer = true;
  /// Noise of the cloud, if known (m): seeds a robust start. 0: unknown.
  double prior_sigma = 0;
  bool quadratic = true;  // false: planes only (too few points for a quadric)
};

/// Fits layers to `points_L` (local frame), which lie in a ball of `radius` around the origin.
[[nodiscard]] LayeredFit fit_layers(const std::vector<Eigen::Vector3d>& points_L, double radius,
                                    const LayeredFitOptions& options);

}  // namespace vbic::planning::detail
