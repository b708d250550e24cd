#include "vbic/autonomy/contact_phases.hpp"

#include "vbic/autonomy/default_gains.hpp"
#include "vbic/autonomy/interaction_setpoint.hpp"
#include "vbic/autonomy/setpoint_ramp.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <string>
#include <vector>

namespace vbic::autonomy {
namespace {

// The touch, as the tool's force/torque sensor tells it: a force above kTouchForceN.
bool felt(const ControlRecord& record) { return record.W_E_sensed.tail<3>().norm() > kTouchForceN; }

}  // namespace

std::size_t force_window_ticks(double control_rate_hz) {
  return std::max<std::size_t>(1, std::lround(kForceWindowS * control_rate_hz));
}

ApproachOutcome approach(MissionFlight& flight, const planning::InteractionTrajectory& trajectory) {
  flight.set_phase(MissionPhase::approach);
  const double t0 = flight.time_s();
  const MissionParams& params = flight.params();
  FlightController& controller = flight.controller();
  ApproachOutcome out;
  const planning::DesiredState first = trajectory.at(0.0);
  const auto surface_offset = [&](double out_m) {
    geometry::Posed X = first.X_WD;
    X.translation() = first.p_WF + out_m * first.n_W;  // along the normal, no force offset
    return X;
  };
  flight.fly_ramp(surface_offset(kStandoffM), params.scan.speed_mps, 2.0);
  flight.set_phase(MissionPhase::contact);
  // Still on the free-flight gains: the stiff interaction gains are for a tool held by the
  // surface; in free air they ring under the state's noise and latency (docs/control.md).
  flight.fly_ramp(surface_offset(kTouchZoneM), params.timing.approach_speed_mps, 0.5);
  // In at the touch speed, up to kOvertravelM beyond the mapped surface, until the touch.
  const SetpointRamp creep = make_setpoint_ramp(controller.last().X_WD, surface_offset(-kOvertravelM), params.timing.touch_speed_mps);
  controller.set_setpoint(creep.source);
  const double tick_s = 1.0 / params.control_rate_hz;
  const double creep_end_s = flight.time_s() + creep.duration_s;
  // The touch on the sensor's mean over its last readings: one reading with an ideal sensor, the
  // 50 ms window (kForceWindowS) with a noisy one, so that noise in free air is no touch.
  const std::size_t touch_window = params.force_sensor_noise_N > 0 ? force_window_ticks(params.control_rate_hz) : 1;
  std::deque<Eigen::Vector3d> recent{controller.last().W_E_sensed.tail<3>()};  // the way in may have felt it already
  const auto mean_felt = [&] {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& f : recent) sum += f;
    return (sum / static_cast<double>(recent.size())).norm() > kTouchForceN;
  };
  bool touched = mean_felt();
  const auto feel = [&](const ControlRecord& r) {
    recent.push_back(r.W_E_sensed.tail<3>());
    if (recent.size() > touch_window) recent.pop_front();
    touched = mean_felt();
  };
  while (!touched && flight.time_s() < creep_end_s) flight.fly(tick_s, feel);
  if (!touched) {
    const std::string why = "no touch within " + std::to_string(kOvertravelM * 100).substr(0, 3) + " cm beyond the mapped surface";
    flight.report({MissionPhase::approach, PhaseStatus::no_contact, why, t0, flight.time_s()});
    out.failure = PhaseFailure{PhaseStatus::no_contact, "approach: " + why};
    return out;
  }
  ContactRecord& contact = out.contact;
  contact.touch_s = flight.time_s();
  contact.f_d_N = first.f_d;
  // Where the touch found the surface along the normal, as the robot sees it (the map's error
  // there and the state's): reported, not used. Counting δ_off from it was tried: the map's error
  // varies along the path, so carrying the first footpoint's into the slide made the force worse.
  const Eigen::Vector3d p_WE_touch = (flight.believed_X_WB() * flight.robot().tool.X_BE).translation();
  contact.surface_shift_m = (p_WE_touch - first.p_WF).dot(first.n_W);
  flight.observer().on_touch(contact);
  const control::ImpedanceGains& gains = flight.contact_gains();
  if (!controller.set_gains(gains)) {
    flight.report({MissionPhase::approach, PhaseStatus::tank_empty, "cannot pay for the interaction gains", t0, flight.time_s()});
    out.failure = PhaseFailure{PhaseStatus::tank_empty, "the tank cannot pay for switching to the interaction gains"};
    return out;
  }
  // The force rises with the press ramp's lag matched to the normal axis' damper (setpoint_ramp.hpp).
  const double lag_s = gains.damping(3, 3) / normal_stiffness_N_per_m(gains);
  // (A zero f_d only asks the tool to stay on the surface: it moves there without a press.)
  const SetpointRamp press =
      first.f_d > 0 ? make_press_ramp(controller.last().X_WD, first.X_WD, params.timing.force_rise_s, lag_s, kTouchPreload * first.f_d,
                                      first.f_d)
                    : make_setpoint_ramp(controller.last().X_WD, first.X_WD, params.timing.touch_speed_mps);
  controller.set_setpoint(press.source);
  // The pressing force along the tool, −f_x in E, averaged over kForceWindowS since the touch.
  std::vector<double> pressed_N{-controller.last().W_E_sensed[3]};
  const std::size_t window = force_window_ticks(params.control_rate_hz);
  // Hold until the force has stayed within 5 % of f_d for kSettledS, or give up after the ramp plus kMaxSettleS.
  double in_band_since = NAN;
  const double give_up_s = flight.time_s() + press.duration_s + kMaxSettleS;
  while (flight.time_s() < give_up_s) {
    flight.fly(tick_s, [&](const ControlRecord& r) { pressed_N.push_back(-r.W_E_sensed[3]); });
    const std::size_t last = pressed_N.size() - 1;
    const std::size_t from = last + 1 >= window ? last + 1 - window : 0;
    double sum = 0;
    for (std::size_t k = from; k <= last; ++k) sum += pressed_N[k];
    const double sensed_N = sum / static_cast<double>(last - from + 1);
    const bool in_band = first.f_d <= 0 || std::abs(sensed_N - first.f_d) <= 0.05 * first.f_d;
    if (!in_band) in_band_since = NAN;
    if (in_band && std::isnan(in_band_since)) in_band_since = flight.time_s();
    if (!std::isnan(in_band_since) && flight.time_s() - in_band_since >= kSettledS && controller.trajectory_time_s() >= press.duration_s) {
      break;
    }
  }
  contact.settled = !std::isnan(in_band_since);
  flight.observer().on_pressed(contact);
  char line[200];
  std::snprintf(line, sizeof line, "touched at %.2f s, %+.1f mm from the mapped surface as believed; pressing %.2f N (f_d %.2f N) %.2f s later",
                contact.touch_s - t0, 1e3 * contact.surface_shift_m, pressed_N.back(), first.f_d, flight.time_s() - contact.touch_s);
  // A force that has not settled within the band (the map's error at the first footpoint times
  // K_t,x can exceed 5 % of a small f_d) is a quality figure, not a reason to stop: the slide goes on.
  if (!contact.settled) std::strncat(line, "; not settled within 5 %", sizeof line - std::strlen(line) - 1);
  flight.report({MissionPhase::approach, PhaseStatus::ok, line, t0, flight.time_s()});
  return out;
}

std::optional<PhaseFailure> slide(MissionFlight& flight, const planning::InteractionTrajectory& traj) {
  flight.set_phase(MissionPhase::slide);
  const double t0 = flight.time_s();
  const double rate_hz = flight.params().control_rate_hz;
  FlightController& controller = flight.controller();
  controller.set_setpoint(interaction_setpoint_source(traj));
  int out_of_contact = 0, stalled = 0;
  double tank_min_J = INFINITY;
  std::optional<PhaseFailure> failure;
  const double limit_s = 2.0 * traj.duration() + 10.0;  // the tank may slow the setpoint
  while (controller.trajectory_time_s() < traj.duration() && flight.time_s() - t0 < limit_s && !failure) {
    flight.fly(0.05, [&](const ControlRecord& r) {
      const planning::DesiredState d = traj.at(r.trajectory_time_s);
      tank_min_J = std::min(tank_min_J, r.tank_J);
      // A lost contact, by the force sensor: no force above kTouchForceN where it presses with
      // more than twice that. Where f_d is smaller, a light touch and no touch feel the same.
      if (felt(r)) out_of_contact = 0;
      else if (d.f_d > 2 * kTouchForceN) ++out_of_contact;
      if (out_of_contact > 0.25 * rate_hz && !failure) {
        failure = PhaseFailure{PhaseStatus::contact_lost, "slide: out of contact for 0.25 s at θ-time " + std::to_string(r.trajectory_time_s)};
      }
      // An empty tank stops the setpoint: the controller injects nothing it cannot pay for.
      stalled = r.granted_fraction < 1e-3 ? stalled + 1 : 0;
      if (stalled > rate_hz && !failure) {
        failure = PhaseFailure{PhaseStatus::tank_empty, "slide: the tank could not pay for the setpoint's motion for 1 s (at " +
                                                            std::to_string(r.tank_J) + " J), stopped at θ-time " +
                                                            std::to_string(r.trajectory_time_s)};
      }
    });
  }
  if (!failure && controller.trajectory_time_s() < traj.duration()) {
    failure = PhaseFailure{PhaseStatus::tank_empty, "the tank ran down to " + std::to_string(tank_min_J) +
                                                        " J and slowed the slide beyond twice its duration"};
  }
  char line[160];
  std::snprintf(line, sizeof line, "slid %.1f s of %.1f s, tank min %.1f J", controller.trajectory_time_s(), traj.duration(), tank_min_J);
  flight.report({MissionPhase::slide, failure ? failure->status : PhaseStatus::ok, failure ? failure->message : line, t0, flight.time_s()});
  return failure;
}

void retreat(MissionFlight& flight, const planning::InteractionTrajectory& trajectory) {
  flight.set_phase(MissionPhase::retreat);
  const double t0 = flight.time_s();
  const MissionParams& params = flight.params();
  const planning::DesiredState last = trajectory.at(trajectory.duration());
  geometry::Posed clear = last.X_WD, away = last.X_WD;
  clear.translation() = last.p_WF + kTouchZoneM * last.n_W;
  away.translation() = last.p_WF + 0.3 * last.n_W;
  // Off the surface on the interaction gains, then back to the free-flight ones for the rest.
  flight.fly_ramp(clear, params.timing.approach_speed_mps, 0.5, last.f_d, 0.0);
  const bool switched = flight.controller().set_gains(flight.free_gains());
  flight.fly_ramp(away, params.timing.approach_speed_mps * 2, 1.0);
  flight.report({MissionPhase::retreat, PhaseStatus::ok, switched ? "clear of the surface" : "clear (kept the interaction gains)", t0,
                 flight.time_s()});
}

}  // namespace vbic::autonomy
