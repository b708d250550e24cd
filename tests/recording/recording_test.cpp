// A recording read back holds the very bits that were written, and a damaged one is told apart.
#include "vbic/recording/recording.hpp"

#include "vbic/recording/recording_writer.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <unistd.h>

namespace vbic::recording {
namespace {

namespace fs = std::filesystem;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

class RecordingRoundTrip : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vbic_recording_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    std::mt19937_64 rng(7);
    std::normal_distribution<double> n(0.0, 1.0);
    RecordingSetup setup;
    setup.step_s = 1.0 / 1000;
    RecordedCamera camera;
    camera.intrinsics = geometry::PinholeIntrinsics::from_horizontal_fov(16, 12, 1.0);
    camera.stereo = false;
    setup.camera = camera;
    RecordingWriter writer(dir_, setup);
    writer.begin(5);
    for (int k = 0; k < 4; ++k) {
      robot::ImuSample s;
      s.gyro_B = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 1e-3;
      s.accel_B = Eigen::Vector3d(n(rng), n(rng), 9.81 + n(rng));
      rest_.push_back(s);
    }
    writer.imu_at_rest(5, 0.004, rest_);
    state_.X_WB.linear() = Eigen::AngleAxisd(n(rng), Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized()).toRotationMatrix();
    state_.X_WB.translation() = Eigen::Vector3d(n(rng), n(rng), n(rng));
    state_.V_B << n(rng), n(rng), n(rng), n(rng), n(rng), n(rng);
    writer.motion_capture(5, std::nullopt);
    writer.motion_capture(6, state_);
    wrench_ << 1e-17, -0.0, 3.25, 1.0325894482699098e-308, n(rng), -n(rng);  // a subnormal, as a decaying filter gives
    writer.force_torque(6, {0.006, wrench_});
    thrusts_ = Eigen::VectorXd::NullaryExpr(6, [&] { return 3 + n(rng); });
    writer.command(6, {0.006, thrusts_});
    images_.colour.width = 16, images_.colour.height = 12;
    images_.colour.rgb.resize(16 * 12 * 3);
    for (auto& b : images_.colour.rgb) b = static_cast<std::uint8_t>(rng());
    images_.depth.width = 16, images_.depth.height = 12;
    images_.depth.depth_m.resize(16 * 12);
    for (float& d : images_.depth.depth_m) d = static_cast<float>(0.5 + std::abs(n(rng)));
    images_.depth.depth_m[3] = 0.0f;  // no depth there
    writer.camera(7, images_);
    writer.finish();
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path dir_;
  std::vector<robot::ImuSample> rest_;
  robot::BodyState state_;
  geometry::Wrenchd wrench_;
  Eigen::VectorXd thrusts_;
  perception::CameraImages images_;
};

TEST_F(RecordingRoundTrip, GivesBackEveryBit) {
  const Recording r = read_recording(dir_);
  EXPECT_EQ(r.first_step, 5);
  EXPECT_TRUE(same_bits(r.step_s, 1.0 / 1000));
  ASSERT_EQ(r.imu_at_rest.size(), 1u);
  ASSERT_EQ(r.imu_at_rest[0].samples.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(same_bits(r.imu_at_rest[0].samples[k].gyro_B[i], rest_[k].gyro_B[i]));
      EXPECT_TRUE(same_bits(r.imu_at_rest[0].samples[k].accel_B[i], rest_[k].accel_B[i]));
    }
  }
  EXPECT_TRUE(r.imu.empty());
  ASSERT_EQ(r.motion_capture.size(), 2u);
  EXPECT_FALSE(r.motion_capture.at(5).has_value());
  const robot::BodyState& b = *r.motion_capture.at(6);
  EXPECT_EQ(std::memcmp(b.X_WB.matrix().data(), state_.X_WB.matrix().data(), 16 * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(b.V_B.data(), state_.V_B.data(), 6 * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(r.force_torque.at(6).data(), wrench_.data(), 6 * sizeof(double)), 0);  // -0.0, 1e-17 and the subnormal too
  EXPECT_EQ(std::memcmp(r.commands.at(6).data(), thrusts_.data(), 6 * sizeof(double)), 0);
  const perception::CameraImages images = r.images(7);
  EXPECT_EQ(images.colour.rgb, images_.colour.rgb);
  EXPECT_EQ(images.depth.depth_m, images_.depth.depth_m);
  EXPECT_TRUE(same_bits(images.timestamp_s, 7 * (1.0 / 1000)));
}

TEST_F(RecordingRoundTrip, ADamagedFileIsNamedWithItsLine) {
  const fs::path wrench = dir_ / "mav0" / "wrench0" / "data.csv";
  { std::ofstream(wrench, std::ios::app) << "10000007000000,7,1,2,x,4,5,6\n"; }
  try {
    (void)read_recording(dir_);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("wrench0/data.csv:3: column 5 'x' is not a finite number"), std::string::npos) << e.what();
  }
  { std::ofstream(wrench) << "#timestamp\n10000006000000,9,1,2,3,4,5,6\n"; }  // step column against its timestamp
  EXPECT_THROW((void)read_recording(dir_), std::runtime_error);
  fs::remove(dir_ / "mav0" / "plant.yaml");
  EXPECT_THROW((void)read_recording(dir_), std::runtime_error);
  EXPECT_THROW((void)read_recording(dir_ / "nowhere"), std::runtime_error);
}

}  // namespace
}  // namespace vbic::recording
