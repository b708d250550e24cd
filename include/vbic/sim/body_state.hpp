#pragma once
/// \file
/// The rigid-body state of the vehicle as a motion-capture system reports it.

#include "vbic/geometry/se3.hpp"

namespace vbic::sim {

struct BodyState {
  geometry::Posed X_WB = geometry::Posed::Identity();  ///< body (centre of mass) in world
  geometry::Twistd V_B = geometry::Twistd::Zero();     ///< body twist relative to W, in B: (ω_B; v_B)
};

}  // namespace vbic::sim
