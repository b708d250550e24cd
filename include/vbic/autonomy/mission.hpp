#pragma once
/// \file
/// The robot's whole mission (the paper's Sec. III-B, IV-B) as its phases in flight order, each
/// a function of what the one before handed it: take-off and scan (scan_phases.hpp) → the map
/// (map_phase.hpp) → the contact plan (plan_phase.hpp), with a closer look at its holes when
/// the curve fell into some (rescan_phase.hpp) → approach, slide, retreat (contact_phases.hpp).
/// It runs on a plant's sensors and commands alone: the same lines fly the simulator
/// (scenario::run_mission), replay a recording (recording::replay_mission) or fly a robot.
///
///     autonomy::FlightController controller(plant, robot, controller_params, X_WB_start, hover_thrusts);
///     autonomy::Mission mission(params, plant, controller, observer);
///     const autonomy::MissionOutcome outcome = mission.run();
///
/// A phase that fails (tracking lost, no map, a footpoint not ok, an infeasible path, no touch,
/// an empty tank, contact lost) stops the mission with its status instead of flying on.

#include "vbic/autonomy/flight_controller.hpp"
#include "vbic/autonomy/mission_flight.hpp"
#include "vbic/autonomy/mission_observer.hpp"
#include "vbic/autonomy/mission_params.hpp"
#include "vbic/autonomy/mission_phase.hpp"
#include "vbic/autonomy/plant.hpp"
#include "vbic/control/interaction_controller.hpp"

#include <Eigen/Core>

#include <string>

namespace vbic::autonomy {

struct MissionOutcome {
  PhaseStatus status = PhaseStatus::ok;  ///< ok, or the failed phase's status
  std::string message;
};

/// The flight controller's params for a mission: its rate, the free-flight gains it starts on,
/// the tank. Throws std::invalid_argument for params MissionParams::validate() rejects.
[[nodiscard]] control::InteractionControllerParams mission_controller_params(const MissionParams& params);
/// The rotor thrusts that hold the vehicle still at the start (the controller's first command).
[[nodiscard]] Eigen::VectorXd hover_thrusts_N(const MissionParams& params);

class Mission {
 public:
  /// As MissionFlight (the plant, controller and observer are not owned and must outlive it).
  Mission(const MissionParams& params, Plant& plant, FlightController& controller, MissionObserver& observer);
  /// Flies the mission once, from the plant's present state.
  MissionOutcome run();

 private:
  MissionFlight flight_;
};

}  // namespace vbic::autonomy
