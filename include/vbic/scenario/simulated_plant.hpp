#pragma once
/// \file
/// The simulator as the runtime's plant (autonomy/plant.hpp): the ODE world with its rotors and
/// contact, a motion-capture system and an IMU sampling its true state, the tool's force sensor,
/// and the cameras rendered at the true pose. One period is one physics step. The truth stays
/// on this side: the runtime gets sensor samples only; the evaluator asks the plant.
#include "vbic/autonomy/plant.hpp"
#include "vbic/geometry/se3.hpp"
#include "vbic/sim/force_sensor.hpp"
#include "vbic/sim/imu.hpp"
#include "vbic/sim/motion_capture.hpp"
#include "vbic/sim/world.hpp"

#include <optional>
#include <vector>

namespace vbic::render {
class CameraRig;
}

namespace vbic::scenario {

struct SimulatedCamera {
  render::CameraRig* rig = nullptr;  ///< not owned; must outlive the plant
  geometry::Posed X_BC = geometry::Posed::Identity();
  bool stereo = true;                ///< a stereo pair, else colour + depth
  /// Also render the left camera's depth of a stereo pair (for frame dumps; no mapper reads it).
  bool stereo_left_depth = false;
};

struct SimulatedPlantParams {
  sim::MotionCaptureParams mocap;
  sim::ImuParams imu;
  sim::ForceSensorParams force_sensor;  ///< the tool's force/torque sensor (default: ideal)
  /// Throws std::invalid_argument naming the first bad value.
  void validate() const;
};

class SimulatedPlant final : public autonomy::Plant {
 public:
  /// Samples `world` (not owned; must outlive the plant). Throws std::invalid_argument for
  /// invalid params.
  SimulatedPlant(sim::World& world, const SimulatedPlantParams& params);
  /// The cameras capture() renders (none: capture() throws std::logic_error). Throws
  /// std::invalid_argument without a rig or with a non-rigid X_BC.
  void set_camera(const SimulatedCamera& camera);

  [[nodiscard]] double time_s() const override;
  [[nodiscard]] double step_s() const override;
  robot::ImuSample imu() override;
  std::vector<robot::ImuSample> imu_at_rest(double duration_s) override;
  std::optional<robot::BodyState> motion_capture() override;
  autonomy::WrenchSample force_torque() override;
  perception::CameraImages capture() override;
  void command(const autonomy::RotorCommand& command) override;
  void step() override;

  // The simulator's side, for the evaluator and the scenario's figures.
  [[nodiscard]] sim::World& world() { return world_; }
  [[nodiscard]] const sim::World& world() const { return world_; }
  [[nodiscard]] const sim::Imu& imu_model() const { return imu_; }
  /// The true camera pose and the left depth (stereo_left_depth) of the last capture().
  [[nodiscard]] const geometry::Posed& last_capture_X_WC() const { return last_capture_X_WC_; }
  [[nodiscard]] const io::DepthImage& last_capture_left_depth() const { return last_left_depth_; }

 private:
  // Motion capture observes the true state at the start of every period, once.
  void observe_motion_capture();
  // The force sensor samples the contact once per period too, however often it is read.
  void observe_force_torque();

  sim::World& world_;
  sim::MotionCapture mocap_;
  sim::Imu imu_;
  sim::ForceSensor force_sensor_;
  long force_observed_period_ = -1;
  geometry::Wrenchd force_reading_ = geometry::Wrenchd::Zero();
  std::optional<SimulatedCamera> camera_;
  long periods_ = 0;
  long mocap_observed_period_ = -1;
  geometry::Posed last_capture_X_WC_ = geometry::Posed::Identity();
  io::DepthImage last_left_depth_;
};

}  // namespace vbic::scenario
