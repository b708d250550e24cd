#pragma once
// Internal: the surface normal at a footpoint from local jets, with the radius and the order
// chosen from the data.
//
// A jet is a polynomial height field z = h(x, y) fitted by least squares in a local frame
// whose origin is the footpoint and whose z is the rough normal; the normal is that of h at
// the origin, from its slope (∂h/∂x, ∂h/∂y). A quadric's slope is biased where the
// curvature changes along the surface (the cubic terms: by about κ' r² over a disc of radius
// r), while its noise falls like σ / (r² √λ); a cubic jet removes that bias at about 2.5
// times the noise at the same radius. Both are fitted over a sequence of growing discs from
// one pass of moment sums, and the one taken is:
//  - the radius limit, by Lepski's rule: the largest disc whose slope agrees, within its
//    confidence, with the slopes of every smaller disc (a biased estimate stops agreeing with
//    the less biased ones before its bias exceeds a few of their standard errors);
//  - among the quadrics up to that disc, and the cubic at its own Lepski radius (only where
//    its cubic terms are significant: elsewhere its extra noise buys nothing), the one of
//    least mean squared error, a quadric's bias computed from the cubic terms the cubic jet
//    measured (exactly, for the points at hand).
// The result carries that mean squared error as the normal's uncertainty: noise and bias.

#include <Eigen/Core>

#include <vector>

namespace vbic::planning::detail {

struct JetNormalOptions {
  double start_radius = 0;  ///< the first disc (m): where the surface was established
  double max_radius = 0;    ///< the largest disc (m)
  double growth = 1.2;      ///< ratio of successive radii
  /// Scatter of the sheet across it (m): the floor of the residual scale that gates points.
  double noise_sigma = 0;
  int min_points_quadric = 40;
  int min_points_cubic = 80;
  /// A jet whose slope reaches this on its rim (relative to the local frame) no longer
  /// describes the surface as a height field there: the discs stop growing.
  double max_rim_slope = 1.2;
  /// Lepski's test: two slopes agree while their difference is within this many standard
  /// deviations (the square root of a χ² with 2 degrees of freedom).
  double agreement = 3.0;
  /// The cubic terms are significant when their χ² (4 degrees of freedom) exceeds this
  /// (18.5: p = 0.001 on a surface without them).
  double cubic_significance = 18.5;
};

struct JetNormal {
  bool valid = false;
  Eigen::Vector2d slope = Eigen::Vector2d::Zero();  ///< ∂h/∂x, ∂h/∂y at the origin
  /// Mean squared error of the slope (noise and the estimated bias), per axis pair.
  Eigen::Matrix2d slope_mse = Eigen::Matrix2d::Zero();
  double radius = 0;  ///< of the disc taken (m)
  int order = 0;      ///< 2 (quadric) or 3 (cubic)
  int points = 0;     ///< points the jet taken rests on
  /// The unit normal of the jet at the origin (local frame, +z side).
  [[nodiscard]] Eigen::Vector3d normal() const { return Eigen::Vector3d(-slope.x(), -slope.y(), 1.0).normalized(); }
  /// Standard deviation of the normal's direction per tangent axis (radians): √(tr MSE / 2).
  [[nodiscard]] double sigma_rad() const;
};

/// The normal at the origin of `points_L` (local frame: origin on the surface, z along the
/// rough normal). Points beyond `max_radius` are ignored. Inside `start_radius` the points
/// are kept within 3 robust standard deviations of a quadric started from those flagged in
/// `on_sheet` (the points the fit that established the sheet holds; empty: all), refitted
/// twice on the points it keeps; each further ring of points is gated
/// against the jet of the disc inside it, so outliers and a sheet behind are left out. Invalid
/// when too few points remain. Throws std::invalid_argument for radii that are not finite
/// and positive with start ≤ max, growth ≤ 1, or an `on_sheet` of the wrong size.
[[nodiscard]] JetNormal estimate_jet_normal(const std::vector<Eigen::Vector3d>& points_L, const std::vector<char>& on_sheet,
                                            const JetNormalOptions& options);

}  // namespace vbic::planning::detail
