#include "vbic/scenario/flight_loop.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace vbic::scenario {
namespace {
constexpr double kMaxStepsPerRun = 1e9;

// The members below are built from the params (the motor model from 1 / control_rate_hz):
// validate them first, so that a bad value is reported by its own name.
const FlightLoopParams& validated(const FlightLoopParams& params) {
  params.validate();
  return params;
}
}  // namespace

void FlightLoopParams::validate() const {
  if (!(std::isfinite(control_rate_hz) && control_rate_hz >= 10 && control_rate_hz <= 2000)) {
    throw std::invalid_argument("FlightLoopParams: control_rate_hz must be in [10, 2000], got " +
                                std::to_string(control_rate_hz));
  }
  gains.validate();
  tank.validate();
  mocap.validate();
}

FlightLoop::FlightLoop(sim::World& world, const FlightLoopParams& params)
    : world_(world),
      params_(validated(params)),
      allocator_(world.robot()),
      tank_(params.tank),
      mocap_(params.mocap),
      motors_(params.compensate_motor_lag ? world.robot().motor_time_constant_s : 0.0, 1.0 / params.control_rate_hz,
              world.robot().min_thrust_N, world.robot().max_thrust_N, world.rotor_thrusts_N()) {
  params_.validate();
  const robot::MultirotorDescription& robot = world.robot();
  if (std::abs(params_.gains.mass_kg - robot.mass_kg) > 1e-9 * robot.mass_kg) {
    throw std::invalid_argument("FlightLoop: gains.mass_kg " + std::to_string(params_.gains.mass_kg) +
                                " differs from the robot's " + std::to_string(robot.mass_kg));
  }
  if (!params_.gains.X_BE.isApprox(robot.tool.X_BE, 1e-9)) {
    throw std::invalid_argument("FlightLoop: gains.X_BE differs from the robot's tool");
  }
  hold(world.body_state().X_WB * robot.tool.X_BE);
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
  gains.validate();
  if (std::abs(gains.mass_kg - params_.gains.mass_kg) > 1e-12 || !gains.X_BE.isApprox(params_.gains.X_BE, 1e-12)) {
    throw std::invalid_argument("FlightLoop::set_gains: mass and tool must stay the robot's");
  }
  // The spring's energy at the elongation the controller sees now, before and after.
  const auto measured = state_ ? state_(world_.time_s()) : mocap_.latest(world_.time_s());
  const sim::BodyState state = measured ? *measured : world_.body_state();
  const geometry::Posed X_DE =
      geometry::inverse(source_(trajectory_time_).X_WD) * state.X_WB * params_.gains.X_BE;
  const double added_J =
      control::spring_energy(X_DE, gains.stiffness) - control::spring_energy(X_DE, params_.gains.stiffness);
  if (added_J > 0 && tank_.energy_J() - added_J < tank_.params().min_J) return false;
  last_.spilled_J += tank_.step(0.0, added_J, 1.0).spilled_W;  // a one-off transfer of added_J joules
  params_.gains = gains;
  return true;
}

bool FlightLoop::control_tick() {
  const double t = world_.time_s();
  const double dt = 1.0 / params_.control_rate_hz;
  const auto measured = state_ ? state_(t) : mocap_.latest(t);
  if (!measured) return false;  // nothing delivered yet: the motors keep their last command
  SetpointSample sp = source_(trajectory_time_);
  // The tank pays for the setpoint's motion; what it cannot pay for, the setpoint does not move.
  const control::TankLimitedCommand tanked =
      control::tank_limited_impedance(measured->X_WB, measured->V_B, sp.X_WD, sp.V_D, params_.gains, tank_, dt);
  const control::ImpedanceCommand& cmd = tanked.command;
  trajectory_time_ += tanked.speed_fraction * dt;
  const control::AllocationResult allocation = allocator_.allocate(cmd.W_B, cmd.W_gravity_B);
  world_.command_thrusts(motors_.command(allocation.thrusts_N));

  const sim::BodyState truth = world_.body_state();
  last_.time_s = t;
  last_.trajectory_time_s = trajectory_time_;
  last_.X_WB = truth.X_WB;
  last_.X_WB_measured = measured->X_WB;
  last_.X_WE = truth.X_WB * params_.gains.X_BE;
  last_.X_WD = sp.X_WD;
  last_.W_E_contact = world_.contact().W_E;
  last_.in_contact = world_.contact().in_contact;
  last_.desired_force_N = sp.desired_force_N;
  last_.tank_J = tank_.energy_J();
  last_.spring_J = control::spring_energy(geometry::inverse(sp.X_WD) * last_.X_WE, params_.gains.stiffness);
  last_.kinetic_J = world_.kinetic_energy_J();
  last_.granted_fraction = tanked.speed_fraction;
  last_.dissipated_J += cmd.dissipated_W * dt;
  last_.spilled_J += tanked.tank.spilled_W * dt;
  last_.environment_J = world_.environment_work_J() - environment_at_start_J_;
  last_.allocation_scale = allocation.scale;
  last_.thrusts_N = allocation.thrusts_N;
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
