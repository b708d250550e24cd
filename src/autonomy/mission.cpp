#include "vbic/autonomy/mission.hpp"

#include "vbic/autonomy/contact_phases.hpp"
#include "vbic/autonomy/map_phase.hpp"
#include "vbic/autonomy/plan_phase.hpp"
#include "vbic/autonomy/rescan_phase.hpp"
#include "vbic/autonomy/scan_phases.hpp"
#include "vbic/robot/multirotor.hpp"

#include <Eigen/LU>

#include <optional>
#include <vector>

namespace vbic::autonomy {

control::InteractionControllerParams mission_controller_params(const MissionParams& params) {
  params.validate();
  control::InteractionControllerParams out;
  out.control_rate_hz = params.control_rate_hz;
  out.gains = free_flight_gains(robot::make_tilted_hexarotor(params.vehicle), params.gains);
  out.tank = params.tank;
  out.force_feedback = params.force_feedback;
  return out;
}

Eigen::VectorXd hover_thrusts_N(const MissionParams& params) {
  params.validate();
  const robot::MultirotorDescription robot = robot::make_tilted_hexarotor(params.vehicle);
  geometry::Wrenchd W_g = geometry::Wrenchd::Zero();
  W_g[5] = robot.mass_kg * params.gravity_mps2;
  return Eigen::MatrixXd(robot::wrench_map(robot)).fullPivLu().solve(W_g);
}

Mission::Mission(const MissionParams& params, Plant& plant, FlightController& controller, MissionObserver& observer)
    : flight_(params, plant, controller, observer) {}

MissionOutcome Mission::run() {
  std::optional<PhaseFailure> failure;
  double phase_start_s = flight_.time_s();
  try {
    const ScanPlan scan_plan = plan_mission_scan(flight_);
    take_off(flight_, scan_plan);
    failure = scan(flight_, scan_plan);
    phase_start_s = flight_.time_s();
    MapOutcome map;
    if (!failure) {
      map = build_map(flight_);
      failure = map.failure;
    }
    PlanOutcome contact_plan;
    if (!failure) {
      contact_plan = plan(flight_, map.map);
      failure = contact_plan.failure;
    }
    // One closer look at the holes the curve fell into and at the normals it is unsure of, then
    // the plan once more.
    std::vector<Eigen::Vector3d> look_points_W;
    if (failure && failure->status == PhaseStatus::footpoint_not_ok) look_points_W = contact_plan.plan.hole_points_W;
    if (!failure || failure->status == PhaseStatus::footpoint_not_ok) {
      const std::vector<Eigen::Vector3d>& unsure = contact_plan.plan.uncertain_points_W;
      if (!failure || !look_points_W.empty()) look_points_W.insert(look_points_W.end(), unsure.begin(), unsure.end());
    }
    if (!look_points_W.empty()) {
      phase_start_s = flight_.time_s();
      rescan_holes(flight_, look_points_W, map.map);
      contact_plan = plan(flight_, map.map);
      failure = contact_plan.failure;
    }
    phase_start_s = flight_.time_s();
    if (!failure) failure = approach(flight_, *contact_plan.plan.trajectory).failure;
    phase_start_s = flight_.time_s();
    if (!failure) failure = slide(flight_, *contact_plan.plan.trajectory);
    phase_start_s = flight_.time_s();
    if (!failure) retreat(flight_, *contact_plan.plan.trajectory);
  } catch (const VisionLost& lost) {
    failure = PhaseFailure{PhaseStatus::tracking_lost, std::string(to_string(flight_.phase())) + ": " + lost.message};
    flight_.report({flight_.phase(), PhaseStatus::tracking_lost, lost.message, phase_start_s, flight_.time_s()});
  }
  if (failure) return {failure->status, failure->message};
  return {PhaseStatus::ok, "mission complete"};
}

}  // namespace vbic::autonomy
