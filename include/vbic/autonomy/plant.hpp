#pragma once
/// \file
/// What the robot's code sees of the vehicle and does to it: its sensors and its motors, one
/// sensor period (a physics step of the simulator, an IMU period of a robot) at a time. The
/// runtime (flight_controller.hpp and the mission above it) reads nothing else: no clock, no
/// file, no truth. Behind it stands the simulator (scenario::SimulatedPlant), a recording
/// (autonomy::ReplayPlant) or a robot's drivers.
///
/// Call order within a period: any reads, at most one command(), then step(). imu() gives the
/// period's sample and may be called once per period; the other reads may be repeated.

#include "vbic/geometry/se3.hpp"
#include "vbic/perception/camera_images.hpp"
#include "vbic/robot/body_state.hpp"
#include "vbic/robot/imu_sample.hpp"

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace vbic::autonomy {

/// The tool's force/torque sensor: the wrench the environment applies at the tool tip, in E
/// (torque; force), as of the last period.
struct WrenchSample {
  double time_s = 0;
  geometry::Wrenchd W_E = geometry::Wrenchd::Zero();
};

/// Thrusts for the motors (N per rotor), held until the next command.
struct RotorCommand {
  double time_s = 0;
  Eigen::VectorXd thrusts_N;
};

class Plant {
 public:
  virtual ~Plant() = default;

  /// The sensors' clock now (s) and the length of one period (s).
  [[nodiscard]] virtual double time_s() const = 0;
  [[nodiscard]] virtual double step_s() const = 0;

  /// The IMU's sample over the period that starts now.
  virtual robot::ImuSample imu() = 0;
  /// The samples the IMU gave while the vehicle stood still for `duration_s` before now (a
  /// robot's driver keeps them from power-up; the rest calibration reads them).
  virtual std::vector<robot::ImuSample> imu_at_rest(double duration_s) = 0;
  /// The newest motion-capture state delivered by now, or nothing yet.
  virtual std::optional<robot::BodyState> motion_capture() = 0;
  virtual WrenchSample force_torque() = 0;
  /// The camera(s) now: a stereo pair or colour + depth, as the plant's camera is.
  virtual perception::CameraImages capture() = 0;

  virtual void command(const RotorCommand& command) = 0;
  /// Advances one period.
  virtual void step() = 0;
};

}  // namespace vbic::autonomy
