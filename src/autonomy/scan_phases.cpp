#include "vbic/autonomy/scan_phases.hpp"

#include <cmath>
#include <string>

namespace vbic::autonomy {

ScanPlan plan_mission_scan(const MissionFlight& flight) {
  const MissionParams& p = flight.params();
  return plan_scan(p.box_centre_W, p.box_size, p.X_WB_start.translation(), p.camera.X_BC, flight.robot().tool.X_BE, p.scan);
}

void take_off(MissionFlight& flight, const ScanPlan& scan) {
  flight.set_phase(MissionPhase::takeoff);
  if (flight.params().state_source == StateSource::visual) {
    flight.start_visual_state_source();
    flight.restart_camera();
  }
  flight.fly(0.05);  // the first motion-capture samples arrive
  flight.fly_ramp(scan.X_WB.front() * flight.robot().tool.X_BE, flight.params().scan.speed_mps, 2.0);
  flight.report({MissionPhase::takeoff, PhaseStatus::ok, "at the first viewpoint", 0, flight.time_s()});
}

std::optional<PhaseFailure> scan(MissionFlight& flight, const ScanPlan& scan) {
  flight.set_phase(MissionPhase::scan);
  const double t0 = flight.time_s();
  flight.controller().set_setpoint(scan.source);
  if (!flight.visual()) flight.restart_camera();  // else the camera keeps its cadence
  flight.progress("scan: " + std::to_string(static_cast<int>(std::ceil(scan.duration_s / flight.frame_period_s())) + 1) +
                  " frames over " + std::to_string(static_cast<int>(scan.duration_s)) + " s");
  flight.fly(scan.duration_s + 1e-3);
  if (flight.lost_in_a_row() >= kMaxFramesWithoutPose) {
    flight.report({MissionPhase::scan, PhaseStatus::tracking_lost, flight.last_track_message(), t0, flight.time_s()});
    return PhaseFailure{PhaseStatus::tracking_lost, "scan: no pose for 10 frames in a row (" + flight.last_track_message() + ")"};
  }
  flight.report({MissionPhase::scan, PhaseStatus::ok, std::to_string(flight.frames().size()) + " frames", t0, flight.time_s()});
  return std::nullopt;
}

}  // namespace vbic::autonomy
