#pragma once
/// \file
/// The rigid tool of an aerial manipulator: a boom fixed to the body ending in a rounded tip.
/// The end-effector frame E sits at the tip's foremost point with x_E along the boom, so that
/// "E on the surface" means "touching", and the desired frame's x_D = −n̂ (R_D, Sec. II-D) points the
/// boom into the surface. The tip is a sphere of radius r centred r behind E along x_E.

#include "vbic/geometry/se3.hpp"

#include <Eigen/Core>

namespace vbic::robot {

struct RigidTool {
  geometry::Posed X_BE = geometry::Posed::Identity();  ///< end-effector frame in the body frame
  double tip_radius_m = 0.005;

  /// Centre of the tip sphere in B.
  [[nodiscard]] Eigen::Vector3d p_B_tip_centre() const {
    return X_BE * Eigen::Vector3d(-tip_radius_m, 0.0, 0.0);
  }
  /// Throws std::invalid_argument unless X_BE is a finite rigid motion and the radius is > 0.
  void validate() const;
};

/// A straight boom of `length_m` from the centre of mass along +x_B (forward), E at its end.
/// Throws std::invalid_argument unless both lengths are finite and > 0.
[[nodiscard]] RigidTool make_forward_boom(double length_m, double tip_radius_m = 0.005);

}  // namespace vbic::robot
