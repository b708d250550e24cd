#include "vbic/recording/recording_plant.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace vbic::recording {
namespace {

std::int64_t period_of(const autonomy::Plant& plant) {
  const double h = plant.step_s();
  const auto step = static_cast<std::int64_t>(std::llround(plant.time_s() / h));
  if (static_cast<double>(step) * h != plant.time_s()) {
    throw std::invalid_argument("RecordingPlant: the plant's clock (" + std::to_string(plant.time_s()) +
                                " s) is not step * step_s; a replay could not reproduce it");
  }
  return step;
}

}  // namespace

RecordingPlant::RecordingPlant(autonomy::Plant& plant, RecordingWriter& writer, double writer_step_s)
    : plant_(plant), writer_(writer) {
  if (plant.step_s() != writer_step_s) {
    throw std::invalid_argument("RecordingPlant: the plant's period " + std::to_string(plant.step_s()) +
                                " s is not the recording's " + std::to_string(writer_step_s) + " s");
  }
  step_ = period_of(plant);
  writer.begin(step_);
}

robot::ImuSample RecordingPlant::imu() {
  const robot::ImuSample sample = plant_.imu();
  writer_.imu(step_, sample);
  return sample;
}

std::vector<robot::ImuSample> RecordingPlant::imu_at_rest(double duration_s) {
  std::vector<robot::ImuSample> samples = plant_.imu_at_rest(duration_s);
  writer_.imu_at_rest(step_, duration_s, samples);
  return samples;
}

std::optional<robot::BodyState> RecordingPlant::motion_capture() {
  const std::optional<robot::BodyState> state = plant_.motion_capture();
  if (mocap_recorded_ != step_) writer_.motion_capture(step_, state);
  mocap_recorded_ = step_;
  return state;
}

autonomy::WrenchSample RecordingPlant::force_torque() {
  const autonomy::WrenchSample sample = plant_.force_torque();
  if (wrench_recorded_ != step_) writer_.force_torque(step_, sample);
  wrench_recorded_ = step_;
  return sample;
}

perception::CameraImages RecordingPlant::capture() {
  perception::CameraImages images = plant_.capture();
  writer_.camera(step_, images);
  return images;
}

void RecordingPlant::command(const autonomy::RotorCommand& command) {
  writer_.command(step_, command);
  plant_.command(command);
}

void RecordingPlant::step() {
  plant_.step();
  step_ = period_of(plant_);
}

}  // namespace vbic::recording
