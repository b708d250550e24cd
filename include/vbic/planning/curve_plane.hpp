#pragma once
/// \file
/// The plane in W in which the user's 2D curve γ_d is drawn before it is projected along n̂.

#include <Eigen/Core>

#include <optional>

namespace vbic::planning {

/// Orthonormal frame of the curve plane, all expressed in W (metres / unit vectors).
/// (e1, e2, direction) is right-handed: e1 = e2 × direction, hence e1 × e2 = direction.
/// Seen from the surface looking back along −direction, the curve appears as drawn
/// (x right, y up); seen from behind the plane, looking along the projection, it is mirrored.
struct CurvePlane {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();     ///< p_WO, the curve's (0, 0)
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitY();        ///< curve x axis
  Eigen::Vector3d e2 = Eigen::Vector3d::UnitZ();        ///< curve y axis ("up")
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX(); ///< unit projection direction n̂

  /// Position in W of the curve point (x, y): origin + x e1 + y e2.
  [[nodiscard]] Eigen::Vector3d to_world(const Eigen::Vector2d& xy) const {
    return origin + xy.x() * e1 + xy.y() * e2;
  }
  /// A curve-plane vector (e.g. a tangent dγ/dθ) expressed in W: x e1 + y e2.
  [[nodiscard]] Eigen::Vector3d to_world_direction(const Eigen::Vector2d& v) const {
    return v.x() * e1 + v.y() * e2;
  }
};

/// Builds the plane through `origin` (W, metres) facing the projection `direction` (any
/// length > 0): n = direction/‖direction‖; U = `up` if given (any length > 0), else world z,
/// or world y when |n · z| > 0.9; e2 = normalize(U − (U·n) n); e1 = e2 × n.
/// Throws std::invalid_argument for non-finite inputs, an origin beyond ±1e6 m
/// (geometry::kMaxCoordinate_m), a zero direction or up or one whose norm overflows, or an up
/// within about 1e-6 rad of ±direction (‖Û − (Û·n) n‖ < 1e-6 with Û = U/‖U‖).
[[nodiscard]] CurvePlane make_curve_plane(const Eigen::Vector3d& origin,
                                          const Eigen::Vector3d& direction,
                                          const std::optional<Eigen::Vector3d>& up = std::nullopt);

}  // namespace vbic::planning
