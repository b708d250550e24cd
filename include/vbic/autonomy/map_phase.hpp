#pragma once
/// \file
/// The mapping phase: the global bundle adjustment of the scan's map, the map frame M
/// registered in W on the frames' believed poses, the map and the keyframes' dense cloud in W.

#include "vbic/autonomy/mission_flight.hpp"
#include "vbic/autonomy/mission_phase.hpp"
#include "vbic/autonomy/mission_products.hpp"

#include <optional>

namespace vbic::autonomy {

struct MapOutcome {
  std::optional<PhaseFailure> failure;  ///< `mapping_failed`: no map, or no frame tracked to place it
  MapProducts map;                      ///< its summary always; the rest when there is no failure
};

/// Finishes the flight's mapping session (every frame's result must have been taken: fly() does).
[[nodiscard]] MapOutcome build_map(MissionFlight& flight);

}  // namespace vbic::autonomy
