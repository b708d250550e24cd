// The controller's composition for one tick: impedance law and tank, allocation, motor lag.
#include "vbic/control/interaction_controller.hpp"

#include "vbic/control/spatial_spring.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace vbic::control {

void InteractionControllerParams::validate() const {
  if (!(std::isfinite(control_rate_hz) && control_rate_hz >= 10 && control_rate_hz <= 2000)) {
    throw std::invalid_argument("InteractionControllerParams: control_rate_hz must be in [10, 2000], got " +
                                std::to_string(control_rate_hz));
  }
  gains.validate();
  tank.validate();
  force_feedback.validate();
}

namespace {

void check_robot_gains(const ImpedanceGains& gains, const robot::MultirotorDescription& robot, const char* where) {
  if (std::abs(gains.mass_kg - robot.mass_kg) > 1e-9 * robot.mass_kg) {
    throw std::invalid_argument(std::string(where) + ": gains.mass_kg " + std::to_string(gains.mass_kg) +
                                " differs from the robot's " + std::to_string(robot.mass_kg));
  }
  if (!gains.X_BE.isApprox(robot.tool.X_BE, 1e-9)) {
    throw std::invalid_argument(std::string(where) + ": gains.X_BE differs from the robot's tool");
  }
}

const InteractionControllerParams& validated(const InteractionControllerParams& params,
                                             const robot::MultirotorDescription& robot) {
  params.validate();
  check_robot_gains(params.gains, robot, "InteractionController");
  return params;
}

}  // namespace

InteractionController::InteractionController(const robot::MultirotorDescription& robot,
                                             const InteractionControllerParams& params,
                                             const Eigen::VectorXd& initial_thrusts_N)
    : params_(validated(params, robot)),
      allocator_(robot),
      tank_(params.tank),
      force_feedback_(params.force_feedback),
      motors_(params.compensate_motor_lag ? robot.motor_time_constant_s : 0.0, 1.0 / params.control_rate_hz,
              robot.min_thrust_N, robot.max_thrust_N, initial_thrusts_N) {
  if (initial_thrusts_N.size() != static_cast<Eigen::Index>(robot.rotors.size())) {
    throw std::invalid_argument("InteractionController: " + std::to_string(initial_thrusts_N.size()) +
                                " initial thrusts for " + std::to_string(robot.rotors.size()) + " rotors");
  }
}

ControlTick InteractionController::tick(const robot::BodyState& state, const geometry::Posed& X_WD,
                                        const geometry::Twistd& V_D, const ForceReading& force) {
  const double dt = 1.0 / params_.control_rate_hz;
  ControlTick out;
  // The force loop moves D along x_D first, the tank paying for the spring energy the move adds.
  out.force = force_feedback_.step(force, state.X_WB * params_.gains.X_BE, X_WD, params_.gains, tank_, dt);
  out.X_WD_spring = force_feedback_.corrected(X_WD);
  // The tank pays for the setpoint's motion; what it cannot pay for, the setpoint does not move.
  out.law = tank_limited_impedance(state.X_WB, state.V_B, out.X_WD_spring, force_feedback_.corrected_twist(V_D),
                                   params_.gains, tank_, dt);
  out.allocation = allocator_.allocate(out.law.command.W_B, out.law.command.W_gravity_B);
  out.rotor_commands_N = motors_.command(out.allocation.thrusts_N);
  return out;
}

void InteractionController::check_gains(const ImpedanceGains& gains) const {
  gains.validate();
  if (std::abs(gains.mass_kg - params_.gains.mass_kg) > 1e-12 || !gains.X_BE.isApprox(params_.gains.X_BE, 1e-12)) {
    throw std::invalid_argument("InteractionController::switch_gains: mass and tool must stay the robot's");
  }
}

InteractionController::GainSwitch InteractionController::switch_gains(const ImpedanceGains& gains,
                                                                      const robot::BodyState& state,
                                                                      const geometry::Posed& X_WD) {
  check_gains(gains);
  if (!state.X_WB.matrix().allFinite() || !X_WD.matrix().allFinite()) {
    throw std::invalid_argument("InteractionController::switch_gains: the state and X_WD must be finite");
  }
  // The spring's energy at the elongation the controller sees now, before and after (with D
  // where the force loop has moved it).
  const geometry::Posed X_DE = geometry::inverse(force_feedback_.corrected(X_WD)) * state.X_WB * params_.gains.X_BE;
  const double added_J = spring_energy(X_DE, gains.stiffness) - spring_energy(X_DE, params_.gains.stiffness);
  if (added_J > 0 && tank_.energy_J() - added_J < tank_.params().min_J) return {};
  GainSwitch out;
  out.accepted = true;
  out.spilled_J = tank_.step(0.0, added_J, 1.0).spilled_W;  // a one-off transfer of added_J joules
  params_.gains = gains;
  return out;
}

}  // namespace vbic::control
