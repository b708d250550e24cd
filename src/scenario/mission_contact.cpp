// Contact: the approach to the first footpoint, the slide along the path, the retreat.
#include "mission_phases.hpp"
#include "mission_evaluator.hpp"

#include <cstring>

namespace vbic::scenario::detail {

// The approach: out along the first footpoint's normal at the scan's speed, in at the
// approach speed to 2 cm before the surface the map shows, then at the touch speed until the
// tool's force sensor feels the surface. Only then does the force rise (the paper: approach,
// then build up the force), smoothly, to f_d; the slide starts once it has settled.
std::optional<PhaseFailure> Mission::approach() {
  phase_ = Phase::approach;
  const double t0 = world_->time_s();
  const planning::DesiredState first = trajectory_->at(0.0);
  const auto surface_offset = [&](double out_m) {
    geometry::Posed X = first.X_WD;
    X.translation() = first.p_WF + out_m * first.n_W;  // along the normal, no force offset
    return X;
  };
  fly_ramp(surface_offset(kStandoffM), sc_.scan.speed_mps, 2.0);
  phase_ = Phase::contact;
  // Still on the free-flight gains: the stiff interaction gains are for a tool held by the
  // surface; in free air they ring under the state's noise and latency (docs/control.md).
  fly_ramp(surface_offset(kTouchZoneM), sc_.timing.approach_speed_mps, 0.5);
  // In at the touch speed, up to kOvertravelM beyond the mapped surface, until the touch.
  const SetpointRamp creep = make_setpoint_ramp(loop_->last().X_WD, surface_offset(-kOvertravelM), sc_.timing.touch_speed_mps);
  loop_->set_setpoint(creep.source);
  const double tick_s = 1.0 / sc_.gains.control_rate_hz;
  const double creep_end_s = world_->time_s() + creep.duration_s;
  while (!touched() && world_->time_s() < creep_end_s) fly(tick_s);
  if (!touched()) {
    const std::string why = "no touch within " + std::to_string(kOvertravelM * 100).substr(0, 3) + " cm beyond the mapped surface";
    report({"approach", "no_contact", why, t0, world_->time_s()});
    return PhaseFailure{"no_contact", "approach: " + why};
  }
  touch_s_ = world_->time_s();
  touch_log_index_ = log_.size() - 1;
  if (!loop_->set_gains(contact_gains_)) {
    report({"approach", "tank_empty", "cannot pay for the interaction gains", t0, world_->time_s()});
    return PhaseFailure{"tank_empty", "the tank cannot pay for switching to the interaction gains"};
  }
  // Where the touch found the surface along the normal, as the robot sees it (the map's error
  // there and the state's): reported, not used. Counting δ_off from it was tried: the map's error
  // varies along the path, so carrying the first footpoint's into the slide made the force worse.
  const Eigen::Vector3d p_WE_touch = (believed_X_WB() * robot_.tool.X_BE).translation();
  surface_shift_m_ = (p_WE_touch - first.p_WF).dot(first.n_W);
  // The force rises with the press ramp's lag matched to the normal axis' damper (setpoint_ramp.hpp).
  const double lag_s = contact_gains_.damping(3, 3) / normal_stiffness_N_per_m(contact_gains_);
  // (A zero f_d only asks the tool to stay on the surface: it moves there without a press.)
  const SetpointRamp press =
      first.f_d > 0 ? make_press_ramp(loop_->last().X_WD, first.X_WD, sc_.timing.force_rise_s, lag_s,
                                      kTouchPreload * first.f_d, first.f_d)
                    : make_setpoint_ramp(loop_->last().X_WD, first.X_WD, sc_.timing.touch_speed_mps);
  loop_->set_setpoint(press.source);
  // Hold until the force has stayed within 5 % of f_d for kSettledS, or give up after the ramp plus kMaxSettleS.
  double in_band_since = NAN;
  const double give_up_s = world_->time_s() + press.duration_s + kMaxSettleS;
  while (world_->time_s() < give_up_s) {
    fly(tick_s);
    // The robot decides on its force sensor: the pressing force along the tool, −f_x in E,
    // averaged over kForceWindowS as a force/torque sensor's reading is filtered.
    const double sensed_N =
        window_mean(log_, touch_log_index_, log_.size() - 1, force_window_rows(), [](const LogRow& r) { return -r.sample.W_E_contact[3]; });
    const bool in_band = first.f_d <= 0 || std::abs(sensed_N - first.f_d) <= 0.05 * first.f_d;
    if (!in_band) in_band_since = NAN;
    if (in_band && std::isnan(in_band_since)) in_band_since = world_->time_s();
    if (!std::isnan(in_band_since) && world_->time_s() - in_band_since >= kSettledS &&
        loop_->trajectory_time_s() >= press.duration_s) {
      break;
    }
  }
  MissionMetrics& m = result_.metrics;
  // Evaluated on the true contact force (averaged as the sensor's; mission_evaluator.hpp).
  const TouchAccuracy touch = evaluate_touch(log_, touch_log_index_, touch_s_, first.f_d, force_window_rows());
  m.force_settle_s = touch.force_settle_s;
  m.first_touch_peak_N = touch.first_touch_peak_N;
  char line[200];
  std::snprintf(line, sizeof line, "touched at %.2f s, %+.1f mm from the mapped surface as believed; pressing %.2f N (f_d %.2f N) %.2f s later, peak %.2f N",
                touch_s_ - t0, 1e3 * surface_shift_m_, normal_force(), first.f_d, world_->time_s() - touch_s_, m.first_touch_peak_N);
  // A force that has not settled within the band (the map's error at the first footpoint times
  // K_t,x can exceed 5 % of a small f_d) is a quality figure, not a reason to stop: the slide goes on.
  if (std::isnan(in_band_since)) std::strncat(line, "; not settled within 5 %", sizeof line - std::strlen(line) - 1);
  report({"approach", "ok", line, t0, world_->time_s()});
  say(std::string("approach: ") + line);
  return std::nullopt;
}

// The rows of kForceWindowS, the force/torque sensor's filter.
std::size_t Mission::force_window_rows() const {
  return std::max<std::size_t>(1, std::lround(kForceWindowS * sc_.gains.control_rate_hz));
}

// The touch, as the tool's force/torque sensor tells it (no ground truth): a force above kTouchForceN.
bool Mission::touched() const {
  return !log_.empty() && log_.back().sample.W_E_contact.tail<3>().norm() > kTouchForceN;
}

std::optional<PhaseFailure> Mission::slide() {
  phase_ = Phase::slide;
  const double t0 = world_->time_s();
  const planning::InteractionTrajectory& traj = *trajectory_;
  loop_->set_setpoint(interaction_setpoint_source(traj));
  const std::size_t first_row = log_.size();
  int out_of_contact = 0, stalled = 0;
  std::optional<PhaseFailure> failure;
  const double limit_s = 2.0 * traj.duration() + 10.0;  // the tank may slow the setpoint
  while (loop_->trajectory_time_s() < traj.duration() && world_->time_s() - t0 < limit_s && !failure) {
    fly(0.05, [&](const LoopSample& s) {
      const planning::DesiredState d = traj.at(s.trajectory_time_s);
      // The robot tells a lost contact by its force sensor (the truth's contact flag is the
      // metrics'): no force above kTouchForceN where it presses with more than twice that.
      // Where f_d is smaller, a light touch and no touch feel the same, so nothing is concluded.
      const bool felt = s.W_E_contact.tail<3>().norm() > kTouchForceN;
      if (felt) out_of_contact = 0;
      else if (d.f_d > 2 * kTouchForceN) ++out_of_contact;
      if (out_of_contact > 0.25 * sc_.gains.control_rate_hz && !failure) {
        failure = PhaseFailure{"contact_lost", "slide: out of contact for 0.25 s at θ-time " + std::to_string(s.trajectory_time_s)};
      }
      // An empty tank stops the setpoint: the controller injects nothing it cannot pay for.
      stalled = s.granted_fraction < 1e-3 ? stalled + 1 : 0;
      if (stalled > sc_.gains.control_rate_hz && !failure) {
        failure = PhaseFailure{"tank_empty", "slide: the tank could not pay for the setpoint's motion for 1 s (at " +
                                                 std::to_string(s.tank_J) + " J), stopped at θ-time " +
                                                 std::to_string(s.trajectory_time_s)};
      }
    });
  }
  // Against the truth (mission_evaluator.hpp): the slide's rows, and every row since the touch.
  const SlideAccuracy accuracy = evaluate_slide(std::span<const LogRow>(log_).subspan(first_row), traj);
  MissionMetrics& m = result_.metrics;
  m.force_rmse_N = accuracy.force_rmse_N;
  m.path_rmse_m = accuracy.path_rmse_m;
  m.contact_fraction = accuracy.contact_fraction;
  m.tank_min_J = accuracy.tank_min_J;
  m.contact_losses = contact_losses(log_, touch_log_index_);
  X_WB_mid_slide_ = accuracy.X_WB_mid_slide;
  if (!failure && loop_->trajectory_time_s() < traj.duration()) {
    failure = PhaseFailure{"tank_empty", "the tank ran down to " + std::to_string(accuracy.tank_min_J) +
                                             " J and slowed the slide beyond twice its duration"};
  }
  char line[160];
  std::snprintf(line, sizeof line, "force RMS error %.3f N, path RMS error %.1f mm, contact %.1f %%, tank min %.1f J",
                m.force_rmse_N, 1e3 * m.path_rmse_m, 100 * m.contact_fraction, m.tank_min_J);
  report({"slide", failure ? failure->status : "ok", failure ? failure->message : line, t0, world_->time_s()});
  say(std::string("slide: ") + line);
  return failure;
}

std::optional<PhaseFailure> Mission::retreat() {
  phase_ = Phase::retreat;
  const double t0 = world_->time_s();
  const planning::DesiredState last = trajectory_->at(trajectory_->duration());
  geometry::Posed clear = last.X_WD, away = last.X_WD;
  clear.translation() = last.p_WF + kTouchZoneM * last.n_W;
  away.translation() = last.p_WF + 0.3 * last.n_W;
  // Off the surface on the interaction gains, then back to the free-flight ones for the rest.
  fly_ramp(clear, sc_.timing.approach_speed_mps, 0.5, last.f_d, 0.0);
  const bool switched = loop_->set_gains(free_gains_);
  fly_ramp(away, sc_.timing.approach_speed_mps * 2, 1.0);
  report({"retreat", "ok", switched ? "clear of the surface" : "clear (kept the interaction gains)", t0,
                            world_->time_s()});
  return std::nullopt;
}

}  // namespace vbic::scenario::detail
