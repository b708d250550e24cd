// The recording plant passes everything through and writes each read once per period.
#include "vbic/recording/recording_plant.hpp"

#include "vbic/recording/recording.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

namespace vbic::recording {
namespace {

namespace fs = std::filesystem;

// Readings that change every period, on a clock that may be made to leave its grid.
class CountingPlant final : public autonomy::Plant {
 public:
  [[nodiscard]] double time_s() const override { return static_cast<double>(step_) * 1e-3 + offset_s; }
  [[nodiscard]] double step_s() const override { return 1e-3; }
  robot::ImuSample imu() override {
    robot::ImuSample s;
    s.time_s = time_s();
    s.gyro_B.x() = static_cast<double>(step_);
    return s;
  }
  std::vector<robot::ImuSample> imu_at_rest(double) override { return {imu(), imu()}; }
  std::optional<robot::BodyState> motion_capture() override {
    if (step_ == 0) return std::nullopt;
    robot::BodyState s;
    s.X_WB.translation().x() = 0.1 * static_cast<double>(step_);
    return s;
  }
  autonomy::WrenchSample force_torque() override {
    geometry::Wrenchd W = geometry::Wrenchd::Zero();
    W[3] = -static_cast<double>(step_);
    return {time_s(), W};
  }
  perception::CameraImages capture() override { throw std::logic_error("no camera"); }
  void command(const autonomy::RotorCommand& c) override { commanded = c.thrusts_N; }
  void step() override { ++step_; }

  double offset_s = 0;
  Eigen::VectorXd commanded;

 private:
  long step_ = 0;
};

TEST(RecordingPlant, PassesThroughAndRecordsEachReadOncePerPeriod) {
  const fs::path dir = fs::temp_directory_path() / ("vbic_recording_plant_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  CountingPlant inner;
  {
    RecordingWriter writer(dir, RecordingSetup{});
    RecordingPlant plant(inner, writer, 1e-3);
    EXPECT_EQ(plant.imu_at_rest(0.002).size(), 2u);
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(plant.imu().gyro_B.x(), k);
      (void)plant.motion_capture();
      (void)plant.motion_capture();  // again in the same period: written once
      EXPECT_EQ(plant.force_torque().W_E[3], -k);
      plant.command({plant.time_s(), Eigen::VectorXd::Constant(6, k)});
      EXPECT_EQ(inner.commanded[0], k);
      plant.step();
    }
    writer.finish();
  }
  const Recording r = read_recording(dir);
  EXPECT_EQ(r.imu.size(), 4u);
  EXPECT_EQ(r.motion_capture.size(), 4u);
  EXPECT_FALSE(r.motion_capture.at(0).has_value());
  EXPECT_DOUBLE_EQ(r.motion_capture.at(3)->X_WB.translation().x(), 0.1 * 3);
  EXPECT_EQ(r.force_torque.at(2)[3], -2);
  EXPECT_EQ(r.commands.size(), 4u);
  EXPECT_EQ(r.commands.at(3)[5], 3);
  fs::remove_all(dir);
}

TEST(RecordingPlant, RefusesAClockAReplayCouldNotReproduce) {
  const fs::path dir = fs::temp_directory_path() / ("vbic_recording_plant_clock_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  CountingPlant inner;
  RecordingWriter writer(dir, RecordingSetup{});
  EXPECT_THROW(RecordingPlant(inner, writer, 2e-3), std::invalid_argument);  // another period
  inner.offset_s = 0.3e-3;
  EXPECT_THROW(RecordingPlant(inner, writer, 1e-3), std::invalid_argument);  // off the grid
}

}  // namespace
}  // namespace vbic::recording
