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
  /// The scatter across the sheet at the local origin (sigma is along the local z; a sheet
  /// tilted in the local frame is thinner than it looks there), metres.
  [[nodiscard]] double sigma_across(double radius) const;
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
  /// Noise of the cloud, if known (m): seeds a robust start, and a sheet more than 1.3 times
  /// as thick is tried as two. 0: unknown.
  double prior_sigma = 0;
  bool quadratic = true;  // false: planes only (too few points for a quadric)
};

/// Fits layers to `points_L` (local frame), which lie in a ball of `radius` around the origin.
[[nodiscard]] LayeredFit fit_layers(const std::vector<Eigen::Vector3d>& points_L, double radius,
                                    const LayeredFitOptions& options);

/// The verdict of `fit_single_sheet` on its residuals.
enum class SheetVerdict {
  one_sheet,  ///< one sheet with the cloud's noise and no structure
  undecided,  ///< only the residuals' shape is off: one sheet or two, more points would tell
  structured, ///< too few points in the band, scatter, skew, or more points in front than in it
};
struct SingleSheetFit {
  SurfaceLayer layer;  ///< responsibilities are 1 for the band's points, 0 for the others
  SheetVerdict verdict = SheetVerdict::structured;
};

/// The clean case, cheaply: one quadric height field fitted by least squares to the points
/// within a band of `noise_sigma` (the cloud's noise) around it, refined from the plane z = 0
/// of the local frame, and a test of its residuals (see `test_residuals` in the source). Only
/// a `one_sheet` verdict makes the fit usable; otherwise the mixture of `fit_layers` is needed.
[[nodiscard]] SingleSheetFit fit_single_sheet(const std::vector<Eigen::Vector3d>& points_L, double radius,
                                              double noise_sigma);

}  // namespace vbic::planning::detail
