#pragma once
/// \file
/// The closed loop of the paper's Sec. II-D on the robot's side: at its own rate (200 Hz
/// default; the paper's loop ran at 150 Hz, Sec. IV-A) the state (motion capture, or an
/// estimate the caller keeps) and the setpoint go through control::InteractionController
/// (impedance → tank → allocation → motor-lag inversion), whose commands go to the plant's
/// motors and are held for its periods until the next tick. The setpoint follows a trajectory
/// clock that the tank slows when it cannot pay for the setpoint's motion.
///
/// It reads the plant only (plant.hpp): what it logs per tick is what the robot knows. The
/// simulator's side of the same tick (true pose, energy) is scenario::FlightLoop's.

#include "vbic/autonomy/plant.hpp"
#include "vbic/control/interaction_controller.hpp"
#include "vbic/geometry/se3.hpp"
#include "vbic/planning/setpoint.hpp"
#include "vbic/robot/multirotor.hpp"

#include <Eigen/Core>

#include <functional>
#include <optional>

namespace vbic::autonomy {

/// One control tick as the robot saw and decided it.
struct ControlRecord {
  double time_s = 0;
  double trajectory_time_s = 0;
  geometry::Posed X_WB_measured = geometry::Posed::Identity();  ///< the state the controller used
  geometry::Posed X_WD = geometry::Posed::Identity();         ///< the setpoint source's D
  geometry::Posed X_WD_spring = geometry::Posed::Identity();  ///< D' the spring pulled to: D moved by the force loop
  double force_correction_N = 0;                              ///< the force loop's f_c (0 while off)
  geometry::Wrenchd W_E_sensed = geometry::Wrenchd::Zero();     ///< the tool's force/torque sensor
  double desired_force_N = 0;
  double tank_J = 0;
  double granted_fraction = 1;  ///< the tank's share of the setpoint's motion this tick
  double allocation_scale = 1;  ///< 1: the wrench was delivered in full
  Eigen::VectorXd thrusts_N;    ///< allocated this tick (what the motors should deliver)
  double dissipated_J = 0;      ///< by the damping injection since the start (cumulative)
  double spilled_J = 0;         ///< of that (and of energy the ports returned), not stored: tank full
};

class FlightController {
 public:
  /// Drives `plant` (not owned; must outlive the controller), holding the tool at
  /// X_WB_start · X_BE until told otherwise, with `initial_thrusts_N` as the motors' last
  /// command. Throws std::invalid_argument for invalid params (as control::InteractionController),
  /// a non-rigid start pose or thrusts of the wrong size.
  FlightController(Plant& plant, const robot::MultirotorDescription& robot,
                   const control::InteractionControllerParams& params, const geometry::Posed& X_WB_start,
                   const Eigen::VectorXd& initial_thrusts_N);

  /// Follow `source` from trajectory time `start_s` on. Throws std::invalid_argument for an empty
  /// source or a non-finite start.
  void set_setpoint(planning::SetpointSource source, double start_s = 0.0);
  /// Hold D at X_WD. Throws std::invalid_argument unless it is a finite rigid motion.
  void hold(const geometry::Posed& X_WD);
  /// Switches the gains; the change in spring energy at the current elongation is paid by the
  /// tank (or returned to it). Returns false, keeping the old gains, when the tank cannot pay or
  /// no state has arrived yet to judge the elongation by. Throws std::invalid_argument for
  /// invalid gains or gains of another mass or tool.
  bool set_gains(const control::ImpedanceGains& gains);
  /// Replaces motion capture as the state: `on_step(t)` is called at the start of every plant
  /// period (to integrate the IMU, say) and `state(t)` gives the estimate at a control tick
  /// (nothing: the motors keep their last command). Throws std::invalid_argument when either
  /// function is empty.
  void set_state_source(std::function<void(double t_s)> on_step,
                        std::function<std::optional<robot::BodyState>(double t_s)> state);
  /// Runs for `duration_s` of plant time, calling `on_tick` after every control tick (before the
  /// plant steps on). Throws std::invalid_argument for a duration that is not finite and >= 0 or
  /// is more than 1e9 periods, and what the plant, the controller or the source throw.
  void run_for(double duration_s, const std::function<void(const ControlRecord&)>& on_tick = {});

  [[nodiscard]] double trajectory_time_s() const { return trajectory_time_; }
  [[nodiscard]] planning::SetpointSample setpoint() const { return source_(trajectory_time_); }
  [[nodiscard]] const control::EnergyTank& tank() const { return controller_.tank(); }
  [[nodiscard]] const control::ImpedanceGains& gains() const { return controller_.gains(); }
  /// The last tick's record; before the first tick, the start (hold pose, start pose, initial thrusts).
  [[nodiscard]] const ControlRecord& last() const { return last_; }

 private:
  [[nodiscard]] std::optional<robot::BodyState> measured_state(double t_s);
  bool control_tick();  ///< false before the first state arrives

  Plant& plant_;
  control::InteractionController controller_;
  planning::SetpointSource source_;
  std::function<void(double)> on_step_;
  std::function<std::optional<robot::BodyState>(double)> state_;
  double trajectory_time_ = 0;
  double next_tick_s_ = 0;
  ControlRecord last_;
};

}  // namespace vbic::autonomy
