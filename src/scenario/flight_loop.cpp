#include "vbic/scenario/flight_loop.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace vbic::scenario {
namespace {

constexpr double kMaxStepsPerRun = 1e9;

// The controller's share of the loop's params.
control::InteractionControllerParams controller_params(const FlightLoopParams& params) {
  control::InteractionControllerParams out;
  out.control_rate_hz = params.control_rate_hz;
  out.gains = params.gains;
  out.tank = params.tank;
  out.compensate_motor_lag = params.compensate_motor_lag;
  return out;
}

const FlightLoopParams& validated(const FlightLoopParams& params) {
  params.validate();
  return params;
}

}  // namespace

void FlightLoopParams::validate() const {
  controller_params(*this).validate();  // the rate, the gains, the tank
  mocap.validate();
}

FlightLoop::FlightLoop(sim::World& world, const FlightLoopParams& params)
    : world_(world),
      params_(params),
      controller_(world.robot(), controller_params(validated(params)), world.rotor_thrusts_N()),
      mocap_(params.mocap) {
  hold(world.body_state().X_WB * world.robot().tool.X_BE);
  next_tick_s_ = world.time_s();
  environment_at_start_J_ = world.environment_work_J();
}

void FlightLoop::set_state_source(std::function<void(double, const sim::BodyState&)> on_physics_step,
                                  std::function<std::optional<sim::BodyState>(double)> state) {
  if (!on_physics_step || !state) throw std::invalid_argument("FlightLoop::set_state_source: both functions are needed");
  on_physics_step_ = std::move(on_physics_step);
  state_ = std::move(state);
}

void FlightLoop::set_setpoint(SetpointSource source, double start_s) {
  if (!source) throw std::invalid_argument("FlightLoop::set_setpoint: empty source");
  if (!std::isfinite(start_s)) throw std::invalid_argument("FlightLoop::set_setpoint: start_s must be finite");
  source_ = std::move(source);
  trajectory_time_ = start_s;
}

void FlightLoop::hold(const geometry::Posed& X_WD) {
  if (!X_WD.matrix().allFinite() || !geometry::is_rotation(Eigen::Matrix3d(X_WD.linear()))) {
    throw std::invalid_argument("FlightLoop::hold: X_WD must be a finite rigid motion");
  }
  set_setpoint([X_WD](double) { return SetpointSample{X_WD, geometry::Twistd::Zero(), 0.0}; });
}

bool FlightLoop::set_gains(const control::ImpedanceGains& gains) {
  // The spring's energy is judged at the elongation the controller sees now.
  const auto measured = state_ ? state_(world_.time_s()) : mocap_.latest(world_.time_s());
  const sim::BodyState state = measured ? *measured : world_.body_state();
  const control::InteractionController::GainSwitch change =
      controller_.switch_gains(gains, state, source_(trajectory_time_).X_WD);
  if (!change.accepted) return false;
  last_.spilled_J += change.spilled_J;
  params_.gains = gains;
  return true;
}

bool FlightLoop::control_tick() {
  const double t = world_.time_s();
  const double dt = controller_.period_s();
  const auto measured = state_ ? state_(t) : mocap_.latest(t);
  if (!measured) return false;  // nothing delivered yet: the motors keep their last command
  const SetpointSample sp = source_(trajectory_time_);
  const control::ControlTick tick = controller_.tick(*measured, sp.X_WD, sp.V_D);
  const control::ImpedanceCommand& cmd = tick.law.command;
  trajectory_time_ += tick.law.speed_fraction * dt;
  world_.command_thrusts(tick.rotor_commands_N);

  const control::ImpedanceGains& gains = controller_.gains();
  const sim::BodyState truth = world_.body_state();
  last_.time_s = t;
  last_.trajectory_time_s = trajectory_time_;
  last_.X_WB = truth.X_WB;
  last_.X_WB_measured = measured->X_WB;
  last_.X_WE = truth.X_WB * gains.X_BE;
  last_.X_WD = sp.X_WD;
  last_.W_E_contact = world_.contact().W_E;
  last_.in_contact = world_.contact().in_contact;
  last_.desired_force_N = sp.desired_force_N;
  last_.tank_J = controller_.tank().energy_J();
  last_.spring_J = control::spring_energy(geometry::inverse(sp.X_WD) * last_.X_WE, gains.stiffness);
  last_.kinetic_J = world_.kinetic_energy_J();
  last_.granted_fraction = tick.law.speed_fraction;
  last_.dissipated_J += cmd.dissipated_W * dt;
  last_.spilled_J += tick.law.tank.spilled_W * dt;
  last_.environment_J = world_.environment_work_J() - environment_at_start_J_;
  last_.allocation_scale = tick.allocation.scale;
  last_.thrusts_N = tick.allocation.thrusts_N;
  return true;
}

void FlightLoop::run_for(double duration_s, const std::function<void(const LoopSample&)>& on_tick) {
  if (!(std::isfinite(duration_s) && duration_s >= 0)) {
    throw std::invalid_argument("FlightLoop::run_for: duration_s must be finite and >= 0");
  }
  const double h = world_.step_s();
  // A billion steps is days of simulated time and ages of wall time; beyond, lround overflows.
  if (!(duration_s / h <= kMaxStepsPerRun)) {
    throw std::invalid_argument("FlightLoop::run_for: duration_s " + std::to_string(duration_s) + " is more than 1e9 physics steps of " +
                                std::to_string(h) + " s");
  }
  const long steps = std::lround(duration_s / h);
  for (long k = 0; k < steps; ++k) {
    const double t = world_.time_s();
    if (on_physics_step_) {
      on_physics_step_(t, world_.body_state());
    } else {
      mocap_.observe(t, world_.body_state());
    }
    if (t + 1e-9 >= next_tick_s_) {
      const bool ticked = control_tick();
      next_tick_s_ += 1.0 / params_.control_rate_hz;
      if (ticked && on_tick) on_tick(last_);
    }
    world_.step();
  }
}

}  // namespace vbic::scenario
