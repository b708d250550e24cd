#include "vbic/autonomy/mission_phase.hpp"

namespace vbic::autonomy {

const char* to_string(MissionPhase phase) {
  switch (phase) {
    case MissionPhase::none: return "";
    case MissionPhase::takeoff: return "takeoff";
    case MissionPhase::scan: return "scan";
    case MissionPhase::mapping: return "mapping";
    case MissionPhase::plan: return "plan";
    case MissionPhase::rescan: return "rescan";
    case MissionPhase::approach: return "approach";
    case MissionPhase::contact: return "contact";
    case MissionPhase::slide: return "slide";
    case MissionPhase::retreat: return "retreat";
  }
  return "?";
}

const char* to_string(PhaseStatus status) {
  switch (status) {
    case PhaseStatus::ok: return "ok";
    case PhaseStatus::nothing_seen: return "nothing_seen";
    case PhaseStatus::tracking_lost: return "tracking_lost";
    case PhaseStatus::mapping_failed: return "mapping_failed";
    case PhaseStatus::too_few_map_points: return "too_few_map_points";
    case PhaseStatus::footpoint_not_ok: return "footpoint_not_ok";
    case PhaseStatus::infeasible: return "infeasible";
    case PhaseStatus::no_contact: return "no_contact";
    case PhaseStatus::tank_empty: return "tank_empty";
    case PhaseStatus::contact_lost: return "contact_lost";
  }
  return "?";
}

}  // namespace vbic::autonomy
