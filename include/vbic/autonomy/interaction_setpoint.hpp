#pragma once
/// \file
/// The slide's setpoint: the interaction trajectory (planning/interaction_trajectory.hpp) as
/// the flight loop's setpoint source. The trajectory gives D's twist in W's axes, (ω; dp_WD/dt);
/// the loop wants D's body twist, the same motion in D's axes: V_D = (R_DW ω; R_DW v).

#include "vbic/planning/interaction_trajectory.hpp"
#include "vbic/planning/setpoint.hpp"

namespace vbic::autonomy {

/// The setpoint at trajectory time τ, with f_d logged and tracked by the force loop (when on). Pure, and it validates nothing: it runs
/// every control tick on InteractionTrajectory::at()'s own (valid) output.
[[nodiscard]] planning::SetpointSample interaction_setpoint(const planning::DesiredState& desired);

/// A source that reads `trajectory` (not owned: it must outlive the source). The source throws
/// std::invalid_argument for a non-finite τ, as InteractionTrajectory::at() does.
[[nodiscard]] planning::SetpointSource interaction_setpoint_source(const planning::InteractionTrajectory& trajectory);

}  // namespace vbic::autonomy
