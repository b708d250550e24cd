#pragma once
/// \file
/// Writes a recording (recording_layout.hpp) as a plant is driven: every sensor sample the
/// runtime read, every command it gave, and (from a simulator) the truth. Rows go to disk as
/// they come (a mission's images do not fit in memory); the folder is written under a
/// temporary name and renamed to its own when finish() succeeds, so a run that stops half-way
/// never leaves a recording that looks whole.

#include "vbic/autonomy/mission_params.hpp"
#include "vbic/autonomy/plant.hpp"
#include "vbic/geometry/pinhole_camera.hpp"
#include "vbic/geometry/se3.hpp"
#include "vbic/robot/body_state.hpp"
#include "vbic/robot/imu_sample.hpp"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

namespace vbic::recording {

struct RecordedCamera {
  geometry::PinholeIntrinsics intrinsics;  ///< of the (rectified) images as recorded
  bool stereo = true;                      ///< cam0 + cam1, else cam0 + depth0
  double baseline_m = 0;                   ///< stereo: cam1 sits at +baseline along x of cam0
  geometry::Posed X_BC = geometry::Posed::Identity();  ///< cam0 in the body frame (EuRoC's T_BS)
  double rate_hz = 10;
};

struct RecordingSetup {
  double step_s = 1e-3;      ///< the plant's period; its clock reads step · step_s
  std::optional<RecordedCamera> camera;
  /// Throws std::invalid_argument naming the first bad value.
  void validate() const;
};

class RecordingWriter {
 public:
  /// Starts a recording that finish() puts at `dir`. Throws std::invalid_argument for an invalid
  /// setup or a `dir` that exists and is not an empty folder (a recording is never written over
  /// anything), std::runtime_error when the folder cannot be made.
  RecordingWriter(const std::filesystem::path& dir, const RecordingSetup& setup);
  ~RecordingWriter();  ///< without finish(): the partial folder is removed
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  /// The plant period the recording starts in (before any other call; 0 if never called).
  void begin(std::int64_t first_step);
  /// A sample the runtime read in plant period `step` (its time is step · step_s).
  void imu(std::int64_t step, const robot::ImuSample& sample);
  /// The IMU's samples at rest, read in period `step` (imu_at_rest): `samples[k]` belongs to
  /// period step − samples.size() + k.
  void imu_at_rest(std::int64_t step, double duration_s, const std::vector<robot::ImuSample>& samples);
  void motion_capture(std::int64_t step, const std::optional<robot::BodyState>& state);
  void force_torque(std::int64_t step, const autonomy::WrenchSample& sample);
  /// Needs a camera in the setup (std::logic_error otherwise).
  void camera(std::int64_t step, const perception::CameraImages& images);
  void command(std::int64_t step, const autonomy::RotorCommand& command);
  /// The true state at time_s (EuRoC's state_groundtruth_estimate0), with the IMU's true biases.
  void truth(double time_s, const robot::BodyState& state, const Eigen::Vector3d& gyro_bias_B,
             const Eigen::Vector3d& accel_bias_B);

  /// What the robot was told before its mission (mav0/mission.yaml, recording/mission_file.hpp),
  /// for a replay of the whole mission. Throws std::invalid_argument for params that do not validate.
  void mission(const autonomy::MissionParams& params);
  /// The mission entered `phase` (its name) at time_s (mav0/phases0/data.csv).
  void phase(double time_s, const std::string& phase);
  /// Flushes everything and renames the folder to `dir`. Throws std::system_error (a
  /// std::runtime_error with the errno) on a write failure (the partial folder is then left for inspection, under its temporary name).
  void finish();
  [[nodiscard]] const std::filesystem::path& dir() const { return dir_; }

 private:
  struct Streams;
  std::filesystem::path dir_, partial_;
  RecordingSetup setup_;
  std::unique_ptr<Streams> streams_;
  std::int64_t first_step_ = 0;
  bool finished_ = false;
};

}  // namespace vbic::recording
