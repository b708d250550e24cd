#pragma once
/// \file
/// The closed loop of the paper's Sec. II-D inside the simulated world: the robot's side
/// (autonomy::FlightController: state → impedance → tank → allocation → rotor commands, at its
/// own rate, 200 Hz default) on the simulator as its plant (SimulatedPlant: motion capture, IMU,
/// force sensor, the world's 1 kHz physics steps), with the truth of every tick beside what the
/// robot knew (LoopSample), for tests, logs and metrics.
///
/// Energy tank and its ports (docs/control.md). The tank is filled by the damping injection
/// and pays for every port that can inject energy:
/// - the moving setpoint: the spring's power due to D's motion, and, with the damper relative
///   to the setpoint, the power its moving reference pushes through the damper. When the tank
///   cannot pay, the trajectory clock slows by the granted fraction (the setpoint moves less,
///   never jumps; control/tank_limited_impedance.hpp);
/// - gain changes: raising the stiffness at a non-zero elongation stores energy in the spring,
///   which the tank pays up front, or the change is refused.
/// Everything else (spring, damper, gravity compensation) is passive by construction. Each tick
/// logs an energy audit from the simulator's side (LoopSample::energy_balance_J).

#include "vbic/autonomy/flight_controller.hpp"
#include "vbic/control/interaction_controller.hpp"
#include "vbic/geometry/se3.hpp"
#include "vbic/planning/setpoint.hpp"
#include "vbic/recording/recording_writer.hpp"
#include "vbic/scenario/simulated_plant.hpp"
#include "vbic/sim/imu.hpp"
#include "vbic/sim/motion_capture.hpp"
#include "vbic/sim/world.hpp"

#include <Eigen/Core>

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>

namespace vbic::scenario {

using SetpointSample = planning::SetpointSample;
using SetpointSource = planning::SetpointSource;

struct FlightLoopParams {
  double control_rate_hz = 200.0;
  control::ImpedanceGains gains;     ///< validated; mass and X_BE must be the robot's
  control::EnergyTankParams tank;
  sim::MotionCaptureParams mocap;
  sim::ImuParams imu;                ///< the IMU the plant carries (read by a visual state source)
  bool compensate_motor_lag = true;  ///< invert the rotors' first-order lag (motor_lag_compensator.hpp)
  control::ForceFeedbackParams force_feedback;  ///< the force loop (control/force_feedback.hpp); off by default
  sim::ForceSensorParams force_sensor;          ///< the tool's force/torque sensor; ideal by default
  /// Record every sensor read, every command and the truth of each tick into this folder in the
  /// ASL / EuRoC layout (recording/recording_layout.hpp); empty: no recording. It must not exist
  /// or be an empty folder; finish_recording() puts it there.
  std::filesystem::path record_dir;
  std::optional<recording::RecordedCamera> record_camera;  ///< the camera the recording describes

  /// Throws std::invalid_argument naming the first bad value: control_rate_hz outside
  /// [10, 2000] Hz (or not finite), invalid gains, tank, motion-capture or IMU params.
  void validate() const;
};

/// One row per control tick: what a log and the metrics need.
struct LoopSample {
  double time_s = 0;
  double trajectory_time_s = 0;
  geometry::Posed X_WB = geometry::Posed::Identity();  ///< true body pose
  geometry::Posed X_WB_measured = geometry::Posed::Identity();  ///< the state the controller used
  geometry::Posed X_WE = geometry::Posed::Identity();  ///< true tool pose
  geometry::Posed X_WD = geometry::Posed::Identity();         ///< the setpoint source's D
  geometry::Posed X_WD_spring = geometry::Posed::Identity();  ///< D moved by the force loop: where the spring pulls
  double force_correction_N = 0;                              ///< the force loop's f_c (0 while off)
  geometry::Wrenchd W_E_contact = geometry::Wrenchd::Zero();  ///< the tip's force sensor (last step)
  bool in_contact = false;
  double desired_force_N = 0;
  double tank_J = 0;
  double spring_J = 0;          ///< at the true state, towards X_WD_spring
  double kinetic_J = 0;         ///< true
  double granted_fraction = 1;  ///< the tank's share of the setpoint's motion this tick
  double allocation_scale = 1;  ///< 1: the wrench was delivered in full
  Eigen::VectorXd thrusts_N;    ///< allocated this tick (what the motors should deliver)
  // The energy audit, cumulative since the loop started (J). The damper's dissipation goes to
  // the tank; what a full tank spills is lost; the environment's work is the simulator's own
  // (contact at the tool, wind, drag), independent of the controller's bookkeeping.
  double dissipated_J = 0;      ///< by the damping injection, as the controller computed it
  double spilled_J = 0;         ///< of that (and of energy the ports returned), not stored: tank full
  double environment_J = 0;     ///< work the environment did on the vehicle
  /// kinetic + spring + tank + spilled − environment: constant for a passive closed loop, up to
  /// the sampled control's integration error.
  [[nodiscard]] double energy_balance_J() const { return kinetic_J + spring_J + tank_J + spilled_J - environment_J; }
};

class FlightLoop {
 public:
  ~FlightLoop();
  FlightLoop(const FlightLoop&) = delete;
  FlightLoop& operator=(const FlightLoop&) = delete;
  /// The loop drives `world` (not owned; must outlive the loop). The controller is built from
  /// world.robot(), the description; a build that differs from it (sim::WorldParams::plant)
  /// stays on the simulator's side. Throws std::invalid_argument for invalid parameters, or
  /// gains whose mass or tool differ from the description.
  FlightLoop(sim::World& world, const FlightLoopParams& params);

  /// Follow `source` from trajectory time `start_s` on. Throws std::invalid_argument for an empty
  /// source or a non-finite start.
  void set_setpoint(SetpointSource source, double start_s = 0.0);
  /// Hold D at X_WD. Throws std::invalid_argument unless it is a finite rigid motion.
  void hold(const geometry::Posed& X_WD);
  /// Switches the gains; the change in spring energy at the current elongation is paid by the
  /// tank (or returned to it). Returns false, keeping the old gains, when the tank cannot pay or
  /// no state has arrived yet.
  /// Throws std::invalid_argument for invalid gains or gains of another mass or tool.
  bool set_gains(const control::ImpedanceGains& gains);

  /// Replaces motion capture as the controller's state source: `on_physics_step(t, truth)` is
  /// called before every physics step (to feed a simulated sensor such as an IMU: the truth
  /// goes to the sensor model, never to the controller) and `state(t)` gives the estimate at a
  /// control tick (nothing: the motors keep their last command). Throws std::invalid_argument when
  /// either function is empty.
  void set_state_source(std::function<void(double t_s, const sim::BodyState& truth)> on_physics_step,
                        std::function<std::optional<sim::BodyState>(double t_s)> state);

  /// Runs for `duration_s` of simulated time, calling `on_tick` after every control tick. Throws
  /// std::invalid_argument for a duration that is not finite and >= 0 or is more than 1e9
  /// physics steps, and what the world, the controller or the source throw.
  void run_for(double duration_s, const std::function<void(const LoopSample&)>& on_tick = {});

  [[nodiscard]] double trajectory_time_s() const { return controller_.trajectory_time_s(); }
  [[nodiscard]] const control::EnergyTank& tank() const { return controller_.tank(); }
  [[nodiscard]] const control::ImpedanceGains& gains() const { return controller_.gains(); }
  [[nodiscard]] const LoopSample& last() const { return last_; }
  [[nodiscard]] SimulatedPlant& plant() { return plant_; }
  /// What the robot's code reads and commands: the plant, or the recording plant around it.
  [[nodiscard]] autonomy::Plant& sensors() { return *front_; }
  /// Puts the recording in its folder (FlightLoopParams::record_dir); nothing without one.
  /// Throws std::runtime_error when it cannot be written.
  void finish_recording();
  /// The recording being written (FlightLoopParams::record_dir), or null.
  [[nodiscard]] recording::RecordingWriter* recording_writer() { return writer_.get(); }
  /// The robot's side, e.g. for a state source that reads the plant's sensors itself, or a
  /// mission that flies it (autonomy/mission.hpp); then join_truth() after each of its ticks.
  [[nodiscard]] autonomy::FlightController& controller() { return controller_; }
  /// The truth of the tick the controller has just made, beside what it recorded (run_for()
  /// calls it on every tick; a caller that runs controller() itself calls it).
  const LoopSample& join_truth(const autonomy::ControlRecord& record);

 private:

  SimulatedPlant plant_;
  std::unique_ptr<recording::RecordingWriter> writer_;
  std::unique_ptr<autonomy::Plant> recorder_;
  autonomy::Plant* front_ = nullptr;
  autonomy::FlightController controller_;  // what a robot runs; the plant and the truth are the simulator's
  double environment_at_start_J_ = 0;
  LoopSample last_;
};

}  // namespace vbic::scenario
