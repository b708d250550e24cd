#pragma once
/// \file
/// The mission's first two phases (Sec. III-B): the take-off to the scan's first viewpoint and
/// the scan itself, the camera feeding the mapping session all along (autonomy/mission_flight.hpp).

#include "vbic/autonomy/mission_flight.hpp"
#include "vbic/autonomy/mission_phase.hpp"
#include "vbic/autonomy/scan_path.hpp"

#include <optional>

namespace vbic::autonomy {

/// The scan the mission flies: viewpoints around the box the robot is told of (scan_path.hpp).
[[nodiscard]] ScanPlan plan_mission_scan(const MissionFlight& flight);

/// From the start to the scan's first viewpoint, measuring the IMU first on the visual state
/// source. Never fails by itself (a VisionLost may leave it).
void take_off(MissionFlight& flight, const ScanPlan& scan);

/// Along the scan's viewpoints with the camera running. Fails `tracking_lost` when the camera
/// gave no pose for kMaxFramesWithoutPose frames in a row.
[[nodiscard]] std::optional<PhaseFailure> scan(MissionFlight& flight, const ScanPlan& scan);

}  // namespace vbic::autonomy
