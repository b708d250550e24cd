#pragma once
/// \file
/// A plant that records: it passes every call through to the plant it wraps and writes what
/// the runtime read and commanded (recording_writer.hpp). The runtime cannot tell it is there.
/// A repeated read within one period is recorded once (a plant's reads are stable within a
/// period); the plant's clock must read step · step_s, or a replay could not reproduce it.

#include "vbic/autonomy/plant.hpp"
#include "vbic/recording/recording_writer.hpp"

#include <cstdint>

namespace vbic::recording {

class RecordingPlant final : public autonomy::Plant {
 public:
  /// Both must outlive the recording plant. Throws std::invalid_argument when the plant's period
  /// is not the writer's, or its clock is not on its period grid.
  RecordingPlant(autonomy::Plant& plant, RecordingWriter& writer, double writer_step_s);

  [[nodiscard]] double time_s() const override { return plant_.time_s(); }
  [[nodiscard]] double step_s() const override { return plant_.step_s(); }
  robot::ImuSample imu() override;
  std::vector<robot::ImuSample> imu_at_rest(double duration_s) override;
  std::optional<robot::BodyState> motion_capture() override;
  autonomy::WrenchSample force_torque() override;
  perception::CameraImages capture() override;
  void command(const autonomy::RotorCommand& command) override;
  void step() override;

  [[nodiscard]] std::int64_t period() const { return step_; }

 private:
  autonomy::Plant& plant_;
  RecordingWriter& writer_;
  std::int64_t step_ = 0;
  std::int64_t mocap_recorded_ = -1, wrench_recorded_ = -1;  // the last period each was written for
};

}  // namespace vbic::recording
