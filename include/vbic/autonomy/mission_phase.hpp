#pragma once
/// \file
/// The mission's phases, the outcome of each, and the report a phase gives when it ends. Their
/// names are what log.csv and metrics.json say.

#include <optional>
#include <string>

namespace vbic::autonomy {

/// The phases in flight order; `contact` is the part of the approach after the 2 cm zone.
enum class MissionPhase : unsigned char { none, takeoff, scan, mapping, plan, rescan, approach, contact, slide, retreat };

/// How a phase ended. `ok` goes on to the next one; `nothing_seen` (a rescan that added no
/// points) goes on too; every other status stops the mission.
enum class PhaseStatus : unsigned char {
  ok,
  nothing_seen,
  tracking_lost,       ///< no camera pose for too many frames in a row
  mapping_failed,      ///< the global bundle adjustment gave no map
  too_few_map_points,  ///< fewer than the plan needs
  footpoint_not_ok,    ///< the curve fell off the map, and no rescan filled it
  infeasible,          ///< the path leaves the vehicle's wrench envelope
  no_contact,          ///< the approach went beyond the mapped surface without a touch
  tank_empty,          ///< the energy tank could not pay
  contact_lost,        ///< the force sensor felt nothing for too long during the slide
};

[[nodiscard]] const char* to_string(MissionPhase phase);
[[nodiscard]] const char* to_string(PhaseStatus status);

struct PhaseReport {
  MissionPhase phase = MissionPhase::none;
  PhaseStatus status = PhaseStatus::ok;
  std::string message;
  double start_s = 0, end_s = 0;  ///< plant time
};

/// Why a phase stopped the mission.
struct PhaseFailure {
  PhaseStatus status = PhaseStatus::ok;
  std::string message;
};

}  // namespace vbic::autonomy
