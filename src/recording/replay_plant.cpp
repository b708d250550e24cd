#include "vbic/recording/replay_plant.hpp"

#include <cstring>
#include <stdexcept>
#include <string>

namespace vbic::recording {

ReplayPlant::ReplayPlant(const Recording& recording) : recording_(recording), step_(recording.first_step) {
  comparison_.commands_recorded = static_cast<long>(recording.commands.size());
}

void ReplayPlant::missing(const char* what) const {
  throw std::runtime_error(std::string("replay: the runtime read ") + what + " in period " + std::to_string(step_) + " (t = " +
                           std::to_string(time_s()) + " s), which the recorded run did not: it is not the same run");
}

robot::ImuSample ReplayPlant::imu() {
  const auto it = recording_.imu.find(step_);
  if (it == recording_.imu.end()) missing("the IMU");
  return it->second;
}

std::vector<robot::ImuSample> ReplayPlant::imu_at_rest(double duration_s) {
  if (rest_calls_ >= recording_.imu_at_rest.size()) missing("the IMU at rest");
  const RestCall& call = recording_.imu_at_rest[rest_calls_];
  if (call.step != step_ || call.duration_s != duration_s) missing("the IMU at rest (another period or duration)");
  ++rest_calls_;
  return call.samples;
}

std::optional<robot::BodyState> ReplayPlant::motion_capture() {
  const auto it = recording_.motion_capture.find(step_);
  if (it == recording_.motion_capture.end()) missing("motion capture");
  return it->second;
}

autonomy::WrenchSample ReplayPlant::force_torque() {
  const auto it = recording_.force_torque.find(step_);
  if (it == recording_.force_torque.end()) missing("the force/torque sensor");
  return {time_s(), it->second};
}

perception::CameraImages ReplayPlant::capture() {
  if (!recording_.frames.count(step_)) missing("the camera");
  return recording_.images(step_);
}

void ReplayPlant::command(const autonomy::RotorCommand& command) {
  ++comparison_.commands_replayed;
  const auto it = recording_.commands.find(step_);
  std::string why;
  if (it == recording_.commands.end()) {
    why = "no command was recorded";
  } else if (it->second.size() != command.thrusts_N.size()) {
    why = std::to_string(command.thrusts_N.size()) + " thrusts against " + std::to_string(it->second.size()) + " recorded";
  } else if (std::memcmp(it->second.data(), command.thrusts_N.data(), sizeof(double) * static_cast<std::size_t>(it->second.size())) != 0) {
    for (Eigen::Index i = 0; i < it->second.size() && why.empty(); ++i) {
      if (it->second[i] != command.thrusts_N[i]) {
        char text[160];
        std::snprintf(text, sizeof text, "rotor %ld: %.17g N against %.17g N recorded", static_cast<long>(i), command.thrusts_N[i],
                      it->second[i]);
        why = text;
      }
    }
    if (why.empty()) why = "the bits differ (a signed zero or NaN)";
  }
  if (why.empty()) return;
  if (comparison_.commands_differing++ == 0) {
    comparison_.first_difference = "period " + std::to_string(step_) + " (t = " + std::to_string(time_s()) + " s): " + why;
  }
}

ReplayComparison ReplayPlant::comparison() const { return comparison_; }

}  // namespace vbic::recording
