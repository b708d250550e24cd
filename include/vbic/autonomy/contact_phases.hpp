#pragma once
/// \file
/// The contact (Sec. III-B, IV-B): the approach to the first footpoint along its normal, slowly
/// in the last centimetres until the force sensor feels the touch, the force's rise from there;
/// the slide along the interaction trajectory; the retreat. Every decision is on the force
/// sensor and the controller's own state.

#include "vbic/autonomy/mission_flight.hpp"
#include "vbic/autonomy/mission_phase.hpp"
#include "vbic/autonomy/mission_products.hpp"
#include "vbic/planning/interaction_trajectory.hpp"

#include <optional>

namespace vbic::autonomy {

/// The approach: the standoff it starts from, the zone before the mapped surface that it
/// crosses at the touch speed, how far beyond it looks for the surface, the force that tells a
/// touch (well above a force sensor's noise, far below f_d), the share of f_d pressed at once on
/// the touch (the tool meets the surface at the touch speed and rebounds: pressing from nothing
/// would let it bounce off), how long the force must stay within 5 % of f_d before the slide (at
/// most kMaxSettleS after the rise), and the window a force/torque sensor's reading is filtered over.
inline constexpr double kStandoffM = 0.15;
inline constexpr double kTouchZoneM = 0.02;
inline constexpr double kOvertravelM = 0.03;
inline constexpr double kTouchForceN = 0.2;
inline constexpr double kTouchPreload = 0.25;
inline constexpr double kSettledS = 0.3;
inline constexpr double kForceWindowS = 0.05;
inline constexpr double kMaxSettleS = 3.0;

struct ApproachOutcome {
  std::optional<PhaseFailure> failure;  ///< no_contact, or tank_empty (the interaction gains cannot be paid)
  ContactRecord contact;
};

/// Out along the first footpoint's normal at the scan's speed, in at the approach speed to 2 cm
/// before the surface the map shows, then at the touch speed until the force sensor feels the
/// surface; only then does the force rise (the paper: approach, then build up the force),
/// smoothly, to f_d, and the approach ends once it has settled.
[[nodiscard]] ApproachOutcome approach(MissionFlight& flight, const planning::InteractionTrajectory& trajectory);

/// Along the trajectory, until its end. Fails contact_lost (no force felt for 0.25 s where the
/// path presses) or tank_empty (the tank could not pay for the setpoint's motion).
[[nodiscard]] std::optional<PhaseFailure> slide(MissionFlight& flight, const planning::InteractionTrajectory& trajectory);

/// Off the surface on the interaction gains, then away on the free-flight ones.
void retreat(MissionFlight& flight, const planning::InteractionTrajectory& trajectory);

/// The rows of kForceWindowS at `control_rate_hz`: the force/torque sensor's filter.
[[nodiscard]] std::size_t force_window_ticks(double control_rate_hz);

}  // namespace vbic::autonomy
