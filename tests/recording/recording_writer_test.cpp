// The recording's files as EuRoC readers expect them, and a folder that is never written over.
#include "vbic/recording/recording_writer.hpp"

#include "vbic/io/image_sequence.hpp"
#include "vbic/recording/recording_layout.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

namespace vbic::recording {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("vbic_recording_writer_test_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  return dir;
}

std::vector<std::string> lines_of(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

RecordingSetup stereo_setup() {
  RecordingSetup setup;
  setup.step_s = 1e-3;
  RecordedCamera camera;
  camera.intrinsics = geometry::PinholeIntrinsics::from_horizontal_fov(32, 24, 1.0);
  camera.baseline_m = 0.06;
  camera.X_BC.translation() = Eigen::Vector3d(0.1, 0, 0.05);
  setup.camera = camera;
  return setup;
}

perception::CameraImages small_pair(std::uint8_t shade) {
  perception::CameraImages images;
  for (io::RgbImage* image : {&images.colour, &images.right}) {
    image->width = 32, image->height = 24;
    image->rgb.assign(32 * 24 * 3, shade);
  }
  return images;
}

TEST(RecordingWriter, WritesTheEurocLayoutThatEurocReadersRead) {
  const fs::path dir = fresh_dir("layout");
  {
    RecordingWriter writer(dir, stereo_setup());
    robot::ImuSample s;
    s.accel_B = Eigen::Vector3d(0.1, -0.2, 9.81);
    writer.imu_at_rest(0, 0.002, {s, s});
    for (int step = 0; step < 3; ++step) writer.imu(step, s);
    writer.camera(0, small_pair(10));
    writer.camera(100, small_pair(20));
    Eigen::VectorXd f = Eigen::VectorXd::Constant(6, 3.5);
    writer.command(0, {0.0, f});
    writer.finish();
  }
  EXPECT_FALSE(fs::exists(dir.string() + ".partial"));
  const fs::path mav0 = dir / "mav0";
  // imu0: EuRoC's header, 7 columns, timestamps in ns increasing through the rest samples.
  const std::vector<std::string> imu = lines_of(mav0 / "imu0" / "data.csv");
  ASSERT_EQ(imu.size(), 6u);
  EXPECT_EQ(imu[0].rfind("#timestamp [ns],w_RS_S_x [rad s^-1]", 0), 0u);
  long long previous = 0;
  for (std::size_t k = 1; k < imu.size(); ++k) {
    EXPECT_EQ(std::count(imu[k].begin(), imu[k].end(), ','), 6) << imu[k];
    const long long t = std::stoll(imu[k].substr(0, imu[k].find(',')));
    EXPECT_GT(t, previous);
    previous = t;
  }
  EXPECT_EQ(std::stoll(imu[3].substr(0, imu[3].find(','))), kEpochNs);  // period 0
  // The cameras: vbic's own EuRoC reader pairs cam0 and cam1 by timestamp.
  const io::ImageSequence sequence = io::read_euroc_sequence(dir);
  ASSERT_EQ(sequence.frames.size(), 2u);
  EXPECT_TRUE(sequence.stereo);
  EXPECT_NEAR(sequence.frames[1].timestamp_s - sequence.frames[0].timestamp_s, 0.1, 1e-9);
  // sensor.yaml: T_BS of cam1 is cam0's moved by the baseline along cam0's x.
  std::ifstream yaml(mav0 / "cam1" / "sensor.yaml");
  std::stringstream text;
  text << yaml.rdbuf();
  EXPECT_NE(text.str().find("camera_model: pinhole"), std::string::npos);
  EXPECT_NE(text.str().find("data: [1, 0, 0, 0.16, 0, 1"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("resolution: [32, 24]"), std::string::npos);
  fs::remove_all(dir);
}

TEST(RecordingWriter, NeverWritesOverAnythingAndLeavesNothingHalfWritten) {
  const fs::path dir = fresh_dir("exists");
  fs::create_directories(dir);
  { std::ofstream(dir / "precious.txt") << "keep me"; }
  EXPECT_THROW(RecordingWriter(dir, stereo_setup()), std::invalid_argument);
  EXPECT_TRUE(fs::exists(dir / "precious.txt"));
  fs::remove_all(dir);
  {
    RecordingWriter writer(dir, stereo_setup());
    writer.camera(0, small_pair(1));
    EXPECT_TRUE(fs::exists(dir.string() + ".partial"));
  }  // no finish(): a run that stopped
  EXPECT_FALSE(fs::exists(dir.string() + ".partial"));
  EXPECT_FALSE(fs::exists(dir));
}

TEST(RecordingWriter, RejectsBadSetups) {
  const fs::path dir = fresh_dir("bad");
  RecordingSetup setup = stereo_setup();
  setup.step_s = 0;
  EXPECT_THROW(RecordingWriter(dir, setup), std::invalid_argument);
  setup = stereo_setup();
  setup.camera->baseline_m = 0;
  EXPECT_THROW(RecordingWriter(dir, setup), std::invalid_argument);
  setup = stereo_setup();
  setup.camera->X_BC.linear()(0, 1) = 0.3;
  EXPECT_THROW(RecordingWriter(dir, setup), std::invalid_argument);
  RecordingWriter no_camera(dir, RecordingSetup{});
  EXPECT_THROW(no_camera.camera(0, small_pair(1)), std::logic_error);
  EXPECT_THROW(RecordingWriter(fs::path(), RecordingSetup{}), std::invalid_argument);
}

}  // namespace
}  // namespace vbic::recording
