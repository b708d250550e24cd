#pragma once
/// \file
/// A recording read back (recording_layout.hpp): what the runtime read in each plant period and
/// what it commanded, ready for a replay (replay_plant.hpp). Images stay on disk until asked for.

#include "vbic/perception/camera_images.hpp"
#include "vbic/robot/body_state.hpp"
#include "vbic/robot/imu_sample.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace vbic::recording {

struct RestCall {
  std::int64_t step = 0;   ///< the period it was read in
  double duration_s = 0;
  std::vector<robot::ImuSample> samples;
};

struct Recording {
  std::filesystem::path dir;
  double step_s = 0;
  std::int64_t first_step = 0;
  enum class Camera { none, stereo, rgbd } camera = Camera::none;
  std::map<std::int64_t, robot::ImuSample> imu;  ///< per period (rest samples apart)
  std::vector<RestCall> imu_at_rest;
  std::map<std::int64_t, std::optional<robot::BodyState>> motion_capture;
  std::map<std::int64_t, geometry::Wrenchd> force_torque;
  std::map<std::int64_t, Eigen::VectorXd> commands;
  std::map<std::int64_t, std::string> frames;  ///< the image file stem of each capture
  struct PhaseChange {
    std::int64_t time_ns = 0;  ///< plant time
    std::string phase;
  };
  std::vector<PhaseChange> phases;  ///< a mission's phase changes (mav0/phases0), in order

  /// The images of the capture in period `step`, as recorded (colour and right, or colour and
  /// the exact depth). Throws std::runtime_error naming the file when one cannot be read.
  [[nodiscard]] perception::CameraImages images(std::int64_t step) const;
  [[nodiscard]] double time_of(std::int64_t step) const { return static_cast<double>(step) * step_s; }
};

/// Reads `dir` (the folder holding mav0/). Throws std::runtime_error naming the file and line of
/// the first thing that is missing or malformed.
[[nodiscard]] Recording read_recording(const std::filesystem::path& dir);

}  // namespace vbic::recording
