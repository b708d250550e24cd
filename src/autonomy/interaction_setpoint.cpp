#include "vbic/autonomy/interaction_setpoint.hpp"

namespace vbic::autonomy {

planning::SetpointSample interaction_setpoint(const planning::DesiredState& desired) {
  planning::SetpointSample s;
  s.X_WD = desired.X_WD;
  // For X_WD = (R, p) moving with ω_W and v = dp/dt, X_WD⁻¹ dX_WD/dt has ω_D = R_DW ω_W and
  // v_D = R_DW v: p is D's origin, so no lever term appears.
  const Eigen::Matrix3d R_DW = desired.X_WD.linear().transpose();
  s.V_D << R_DW * desired.V_WD_W.head<3>(), R_DW * desired.V_WD_W.tail<3>();
  s.desired_force_N = desired.f_d;
  s.track_force = true;  // the slide: the force loop, when on, tracks f_d
  return s;
}

planning::SetpointSource interaction_setpoint_source(const planning::InteractionTrajectory& trajectory) {
  return [&trajectory](double tau) { return interaction_setpoint(trajectory.at(tau)); };
}

}  // namespace vbic::autonomy
