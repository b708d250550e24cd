#pragma once
/// \file
/// The rigid-body state of the vehicle: what a state estimate or motion capture gives the
/// controller, and what the simulator reports as the truth (sim::BodyState is this type).
#include "vbic/geometry/se3.hpp"

namespace vbic::robot {

struct BodyState {
  geometry::Posed X_WB = geometry::Posed::Identity();  ///< body (centre of mass) in world
  geometry::Twistd V_B = geometry::Twistd::Zero();     ///< body twist relative to W, in B: (ω_B; v_B)
};

}  // namespace vbic::robot
