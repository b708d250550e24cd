#include "vbic/autonomy/flight_controller.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace vbic::autonomy {
namespace {

constexpr double kMaxStepsPerRun = 1e9;

const geometry::Posed& rigid(const geometry::Posed& X, const char* what) {
  if (!X.matrix().allFinite() || !geometry::is_rotation(Eigen::Matrix3d(X.linear()))) {
    throw std::invalid_argument(std::string("FlightController: ") + what + " must be a finite rigid motion");
  }
  return X;
}

}  // namespace

FlightController::FlightController(Plant& plant, const robot::MultirotorDescription& robot,
                                   const control::InteractionControllerParams& params, const geometry::Posed& X_WB_start,
                                   const Eigen::VectorXd& initial_thrusts_N)
    : plant_(plant), controller_(robot, params, initial_thrusts_N) {
  hold(rigid(X_WB_start, "X_WB_start") * robot.tool.X_BE);
  next_tick_s_ = plant.time_s();
  // Before the first tick, last() is the start: the hold, the start pose, the initial thrusts
  // (a ramp planned from last().X_WD then starts where the vehicle is, not at the origin).
  last_.time_s = plant.time_s();
  last_.X_WB_measured = X_WB_start;
  last_.X_WD = X_WB_start * robot.tool.X_BE;
  last_.thrusts_N = initial_thrusts_N;
  last_.tank_J = controller_.tank().energy_J();
}

void FlightController::set_state_source(std::function<void(double)> on_step,
                                        std::function<std::optional<robot::BodyState>(double)> state) {
  if (!on_step || !state) throw std::invalid_argument("FlightController::set_state_source: both functions are needed");
  on_step_ = std::move(on_step);
  state_ = std::move(state);
}

void FlightController::set_setpoint(planning::SetpointSource source, double start_s) {
  if (!source) throw std::invalid_argument("FlightController::set_setpoint: empty source");
  if (!std::isfinite(start_s)) throw std::invalid_argument("FlightController::set_setpoint: start_s must be finite");
  source_ = std::move(source);
  trajectory_time_ = start_s;
}

void FlightController::hold(const geometry::Posed& X_WD) {
  if (!X_WD.matrix().allFinite() || !geometry::is_rotation(Eigen::Matrix3d(X_WD.linear()))) {
    throw std::invalid_argument("FlightController::hold: X_WD must be a finite rigid motion");
  }
  set_setpoint([X_WD](double) { return planning::SetpointSample{X_WD, geometry::Twistd::Zero(), 0.0}; });
}

std::optional<robot::BodyState> FlightController::measured_state(double t_s) {
  return state_ ? state_(t_s) : plant_.motion_capture();
}

bool FlightController::set_gains(const control::ImpedanceGains& gains) {
  // The spring's energy is judged at the elongation the controller sees now.
  controller_.check_gains(gains);
  const std::optional<robot::BodyState> state = measured_state(plant_.time_s());
  if (!state) return false;
  const control::InteractionController::GainSwitch change =
      controller_.switch_gains(gains, *state, source_(trajectory_time_).X_WD);
  if (!change.accepted) return false;
  last_.spilled_J += change.spilled_J;
  return true;
}

bool FlightController::control_tick() {
  const double t = plant_.time_s();
  const double dt = controller_.period_s();
  const std::optional<robot::BodyState> measured = measured_state(t);
  if (!measured) return false;  // nothing delivered yet: the motors keep their last command
  const planning::SetpointSample sp = source_(trajectory_time_);
  // The force loop reads the tool's sensor (never the truth): the pressing force is −f_x in E.
  const WrenchSample sensed = plant_.force_torque();
  const control::ForceReading force{sp.desired_force_N, -sensed.W_E[3], sp.track_force};
  const control::ControlTick tick = controller_.tick(*measured, sp.X_WD, sp.V_D, force);
  trajectory_time_ += tick.law.speed_fraction * dt;
  plant_.command({t, tick.rotor_commands_N});
  last_.time_s = t;
  last_.trajectory_time_s = trajectory_time_;
  last_.X_WB_measured = measured->X_WB;
  last_.X_WD = sp.X_WD;
  last_.X_WD_spring = tick.X_WD_spring;
  last_.force_correction_N = tick.force.correction_N;
  last_.W_E_sensed = sensed.W_E;
  last_.desired_force_N = sp.desired_force_N;
  last_.tank_J = controller_.tank().energy_J();
  last_.granted_fraction = tick.law.speed_fraction;
  last_.dissipated_J += tick.law.command.dissipated_W * dt;
  last_.spilled_J += tick.law.tank.spilled_W * dt;
  last_.spilled_J += tick.force.spilled_J;
  last_.allocation_scale = tick.allocation.scale;
  last_.thrusts_N = tick.allocation.thrusts_N;
  return true;
}

void FlightController::run_for(double duration_s, const std::function<void(const ControlRecord&)>& on_tick) {
  if (!(std::isfinite(duration_s) && duration_s >= 0)) {
    throw std::invalid_argument("FlightController::run_for: duration_s must be finite and >= 0");
  }
  const double h = plant_.step_s();
  // A billion periods is days of plant time and ages of wall time; beyond, lround overflows.
  if (!(duration_s / h <= kMaxStepsPerRun)) {
    throw std::invalid_argument("FlightController::run_for: duration_s " + std::to_string(duration_s) +
                                " is more than 1e9 periods of " + std::to_string(h) + " s");
  }
  const long steps = std::lround(duration_s / h);
  for (long k = 0; k < steps; ++k) {
    const double t = plant_.time_s();
    if (on_step_) on_step_(t);
    if (t + 1e-9 >= next_tick_s_) {
      const bool ticked = control_tick();
      next_tick_s_ += controller_.period_s();
      if (ticked && on_tick) on_tick(last_);
    }
    plant_.step();
  }
}

}  // namespace vbic::autonomy
