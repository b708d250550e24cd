#pragma once
/// \file
/// The whole controller a robot runs at each control tick (Sec. II-D), in one call:
/// state estimate + setpoint → port-Hamiltonian impedance law with the energy tank paying for
/// the setpoint's motion (tank_limited_impedance.hpp) → wrench allocation to the rotors
/// (allocation.hpp) → inversion of the rotors' lag (motor_lag_compensator.hpp) → rotor
/// commands. Gain switches go through it too, so that the tank pays for the energy they put
/// into the spring. It reads no clock and no simulator: time enters as the tick length.
/// With the force loop on (force_feedback.hpp) the sensor's force moves the spring's setpoint
/// along x_D before the law runs, paid by the same tank.
#include "vbic/control/allocation.hpp"
#include "vbic/control/energy_tank.hpp"
#include "vbic/control/force_feedback.hpp"
#include "vbic/control/impedance_controller.hpp"
#include "vbic/control/motor_lag_compensator.hpp"
#include "vbic/control/tank_limited_impedance.hpp"
#include "vbic/geometry/se3.hpp"
#include "vbic/robot/body_state.hpp"
#include "vbic/robot/multirotor.hpp"

#include <Eigen/Core>

namespace vbic::control {

struct InteractionControllerParams {
  double control_rate_hz = 200.0;    ///< the tick; the paper's loop ran at 150 Hz (Sec. IV-A)
  ImpedanceGains gains;              ///< mass and X_BE must be the robot's
  EnergyTankParams tank;
  bool compensate_motor_lag = true;  ///< invert the rotors' first-order lag
  ForceFeedbackParams force_feedback;  ///< the force loop; off by default (the paper's eq. (7) alone)
  /// Throws std::invalid_argument naming the first bad field (rate outside [10, 2000] Hz).
  void validate() const;
};

/// What one tick decided, for the motors and for a log.
struct ControlTick {
  Eigen::VectorXd rotor_commands_N;  ///< to the motors (lag-compensated, within the thrust limits)
  AllocationResult allocation;       ///< the thrusts the motors should deliver, and the scale
  TankLimitedCommand law;            ///< the impedance command, the tank step, the speed fraction α
  ForceFeedbackStep force;           ///< the force loop's step (nothing while it is off)
  geometry::Posed X_WD_spring = geometry::Posed::Identity();  ///< D' the spring pulled towards (D with the force loop off)
};

class InteractionController {
 public:
  /// Throws std::invalid_argument for invalid params, gains whose mass or tool differ from the
  /// robot's, or initial thrusts of the wrong size.
  InteractionController(const robot::MultirotorDescription& robot, const InteractionControllerParams& params,
                        const Eigen::VectorXd& initial_thrusts_N);

  /// One tick for the state estimate and the setpoint D at X_WD moving with V_D (a body twist
  /// of D, per unit of trajectory time): the caller advances its trajectory clock by
  /// law.speed_fraction / control_rate_hz. `force` feeds the force loop (ignored while it is
  /// off). Throws std::invalid_argument for a non-finite state, setpoint or force (as
  /// impedance_wrench() and ForceFeedback::step() do).
  ControlTick tick(const robot::BodyState& state, const geometry::Posed& X_WD, const geometry::Twistd& V_D,
                   const ForceReading& force = {});

  struct GainSwitch {
    bool accepted = false;
    double spilled_J = 0.0;  ///< energy the spring gave back that a full tank could not keep
  };
  /// Switches the gains at the current elongation X_WD'⁻¹ X_WB X_BE (D' is D moved by the force
  /// loop's correction, which the switch keeps in metres): the energy the new
  /// stiffness adds to the spring is paid by the tank up front (or returned to it). Refused,
  /// keeping the old gains, when the tank cannot pay. Throws std::invalid_argument for invalid
  /// gains or a mass or tool that is not the robot's.
  GainSwitch switch_gains(const ImpedanceGains& gains, const robot::BodyState& state, const geometry::Posed& X_WD);
  /// Throws std::invalid_argument for gains switch_gains() would refuse to take at all: invalid,
  /// or of another mass or tool.
  void check_gains(const ImpedanceGains& gains) const;

  [[nodiscard]] const ImpedanceGains& gains() const { return params_.gains; }
  [[nodiscard]] const EnergyTank& tank() const { return tank_; }
  [[nodiscard]] const ForceFeedback& force_feedback() const { return force_feedback_; }
  [[nodiscard]] double period_s() const { return 1.0 / params_.control_rate_hz; }

 private:
  InteractionControllerParams params_;
  WrenchAllocator allocator_;
  EnergyTank tank_;
  ForceFeedback force_feedback_;
  MotorLagCompensator motors_;
};

}  // namespace vbic::control
