#pragma once
/// \file
/// A moving setpoint for the controller: where the desired frame D is at trajectory time τ, and
/// how fast it moves per unit of τ. Sources are the scan path, ramps between poses and the
/// interaction trajectory; the controller's tank decides how fast τ advances.
#include "vbic/geometry/se3.hpp"

#include <functional>

namespace vbic::planning {

struct SetpointSample {
  geometry::Posed X_WD = geometry::Posed::Identity();
  geometry::Twistd V_D = geometry::Twistd::Zero();  ///< dX_WD/dτ as a body twist of D, in D
  double desired_force_N = 0.0;                      ///< f_d along x_D (logged; δ_off is in X_WD)
  /// The controller's force loop, if it has one, tracks f_d here with the force sensor
  /// (control/force_feedback.hpp); false: the setpoint alone sets the force (ramps, free flight).
  bool track_force = false;
};

using SetpointSource = std::function<SetpointSample(double trajectory_time_s)>;

}  // namespace vbic::planning
