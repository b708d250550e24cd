#pragma once
/// \file
/// A recording as the plant: every read gives back what the recorded run read in the same
/// period, bit for bit, and every command is compared with the recorded one. The runtime that
/// made the recording, fed this plant, must give the same commands (it is deterministic); the
/// comparison says whether it did. Links no simulator, renderer or physics engine.

#include "vbic/autonomy/plant.hpp"
#include "vbic/recording/recording.hpp"

#include <cstdint>
#include <string>

namespace vbic::recording {

struct ReplayComparison {
  long commands_recorded = 0;
  long commands_replayed = 0;
  long commands_differing = 0;  ///< not bit-identical to the recorded command of their period
  std::string first_difference;  ///< where and how, for the first one
  [[nodiscard]] bool identical() const { return commands_differing == 0 && commands_replayed == commands_recorded; }
};

class ReplayPlant final : public autonomy::Plant {
 public:
  /// Starts in the recording's first period; `recording` must outlive the plant.
  explicit ReplayPlant(const Recording& recording);

  [[nodiscard]] double time_s() const override { return recording_.time_of(step_); }
  [[nodiscard]] double step_s() const override { return recording_.step_s; }
  /// Each read throws std::runtime_error when the recording holds no such read in this period:
  /// the runtime asked for something the recorded one did not, so it is not the same run.
  robot::ImuSample imu() override;
  std::vector<robot::ImuSample> imu_at_rest(double duration_s) override;
  std::optional<robot::BodyState> motion_capture() override;
  autonomy::WrenchSample force_torque() override;
  perception::CameraImages capture() override;
  void command(const autonomy::RotorCommand& command) override;
  void step() override { ++step_; }

  [[nodiscard]] ReplayComparison comparison() const;

 private:
  [[noreturn]] void missing(const char* what) const;

  const Recording& recording_;
  std::int64_t step_ = 0;
  std::size_t rest_calls_ = 0;
  ReplayComparison comparison_;
};

}  // namespace vbic::recording
