// Contact: the approach to the first footpoint, the slide along the path, the retreat.
#include "mission_phases.hpp"

namespace vbic::scenario::detail {

std::optional<PhaseFailure> Mission::approach() {
  phase_ = "approach";
  const double t0 = world_->time_s();
  const planning::DesiredState first = trajectory_->at(0.0);
  geometry::Posed standoff = first.X_WD;
  standoff.translation() = first.p_WF + 0.15 * first.n_W;  // 15 cm out along the normal, no offset
  fly_ramp(standoff, sc_.scan.speed_mps, 2.0);
  if (!loop_->set_gains(contact_gains_)) {
    result_.phases.push_back({"approach", "tank_empty", "cannot pay for the interaction gains", t0, world_->time_s()});
    return PhaseFailure{"tank_empty", "the tank cannot pay for switching to the interaction gains"};
  }
  phase_ = "contact";
  fly_ramp(first.X_WD, sc_.timing.approach_speed_mps, 2.0, 0.0, first.f_d);
  int touching = 0, ticks = 0;
  const std::size_t from = log_.size() > 200 ? log_.size() - 100 : 0;  // the last 0.5 s at 200 Hz
  for (std::size_t k = from; k < log_.size(); ++k, ++ticks) touching += log_[k].sample.in_contact;
  if (touching < ticks) {
    const std::string why = "in contact " + std::to_string(touching) + " of the last " + std::to_string(ticks) + " ticks";
    result_.phases.push_back({"approach", "no_contact", why, t0, world_->time_s()});
    return PhaseFailure{"no_contact", "approach: the tool did not settle on the first footpoint (" + why + ")"};
  }
  char line[96];
  std::snprintf(line, sizeof line, "pressing %.2f N (f_d %.2f N)", normal_force(), first.f_d);
  result_.phases.push_back({"approach", "ok", line, t0, world_->time_s()});
  say(std::string("approach: ") + line);
  return std::nullopt;
}

std::optional<PhaseFailure> Mission::slide() {
  phase_ = "slide";
  const double t0 = world_->time_s();
  const planning::InteractionTrajectory& traj = *trajectory_;
  loop_->set_setpoint([&traj](double tau) {
    const planning::DesiredState d = traj.at(tau);
    SetpointSample s;
    s.X_WD = d.X_WD;
    const Eigen::Matrix3d R_DW = d.X_WD.linear().transpose();
    s.V_D << R_DW * d.V_WD_W.head<3>(), R_DW * d.V_WD_W.tail<3>();  // W-frame twist to D's body twist
    s.desired_force_N = d.f_d;
    return s;
  });
  double force_sq = 0, path_sq = 0, tank_min = INFINITY;
  int ticks = 0, contact = 0, out_of_contact = 0;
  std::optional<PhaseFailure> failure;
  const double limit_s = 2.0 * traj.duration() + 10.0;  // the tank may slow the setpoint
  while (loop_->trajectory_time_s() < traj.duration() && world_->time_s() - t0 < limit_s && !failure) {
    fly(0.05, [&](const LoopSample& s) {
      const planning::DesiredState d = traj.at(s.trajectory_time_s);
      ++ticks;
      contact += s.in_contact;
      out_of_contact = s.in_contact ? 0 : out_of_contact + 1;
      const double error = log_.back().normal_force_N - d.f_d;
      force_sq += error * error;
      Eigen::Vector3d e = s.X_WE.translation() - d.p_WF;
      e -= e.dot(d.n_W) * d.n_W;
      path_sq += e.squaredNorm();
      tank_min = std::min(tank_min, s.tank_J);
      if (!X_WB_mid_slide_ && s.trajectory_time_s >= 0.5 * traj.duration()) X_WB_mid_slide_ = s.X_WB;
      if (out_of_contact > 0.25 * sc_.gains.control_rate_hz && !failure) {
        failure = PhaseFailure{"contact_lost", "slide: out of contact for 0.25 s at θ-time " + std::to_string(s.trajectory_time_s)};
      }
    });
  }
  MissionMetrics& m = result_.metrics;
  m.force_rmse_N = ticks ? std::sqrt(force_sq / ticks) : NAN;
  m.path_rmse_m = ticks ? std::sqrt(path_sq / ticks) : NAN;
  m.contact_fraction = ticks ? static_cast<double>(contact) / ticks : NAN;
  m.tank_min_J = tank_min;
  if (!failure && loop_->trajectory_time_s() < traj.duration()) {
    failure = PhaseFailure{"slide_timeout", "the tank slowed the slide beyond twice its duration"};
  }
  char line[160];
  std::snprintf(line, sizeof line, "force RMS error %.3f N, path RMS error %.1f mm, contact %.1f %%, tank min %.1f J",
                m.force_rmse_N, 1e3 * m.path_rmse_m, 100 * m.contact_fraction, m.tank_min_J);
  result_.phases.push_back({"slide", failure ? failure->status : "ok", failure ? failure->message : line, t0, world_->time_s()});
  say(std::string("slide: ") + line);
  return failure;
}

std::optional<PhaseFailure> Mission::retreat() {
  phase_ = "retreat";
  const double t0 = world_->time_s();
  const planning::DesiredState last = trajectory_->at(trajectory_->duration());
  geometry::Posed away = last.X_WD;
  away.translation() = last.p_WF + 0.3 * last.n_W;
  fly_ramp(away, sc_.timing.approach_speed_mps * 2, 1.0, last.f_d, 0.0);
  const bool switched = loop_->set_gains(free_gains_);
  fly(1.0);
  result_.phases.push_back({"retreat", "ok", switched ? "clear of the surface" : "clear (kept the interaction gains)", t0,
                            world_->time_s()});
  return std::nullopt;
}

}  // namespace vbic::scenario::detail
