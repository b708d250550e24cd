#pragma once
// Contact-like impedance gains for control tests: soft along the 0.55 m boom, stiff across it,
// damped relative to the setpoint (the interaction gains' shape, with round numbers).
#include "vbic/control/impedance_controller.hpp"

namespace vbic::testing {

inline control::ImpedanceGains contact_like_gains() {
  control::ImpedanceGains g;
  g.stiffness = control::SpringStiffness::diagonal({60, 400, 400}, {25, 25, 25});
  g.damping.diagonal() << 4, 4, 3, 20, 50, 50;
  g.mass_kg = 2.5;
  g.X_BE = geometry::make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.55, 0, 0));
  g.damp_relative_to_setpoint = true;
  return g;
}

}  // namespace vbic::testing
