#include "vbic/io/frame_folder.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <Eigen/Geometry>

#include <fstream>
#include <sstream>

namespace vbic::io {
namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(FrameFolder, WritesTumPosesAndTheCameraFile) {
  const auto dir = std::filesystem::temp_directory_path() / "vbic_frame_folder_test";
  std::filesystem::create_directories(dir);
  geometry::Posed X = geometry::Posed::Identity();
  X.translation() = Eigen::Vector3d(1, 2, 3);
  X.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  write_tum_poses(dir / "poses.txt", {0.0, 0.5}, {geometry::Posed::Identity(), X});
  std::istringstream lines(slurp(dir / "poses.txt"));
  std::string header, first, second;
  std::getline(lines, header);
  std::getline(lines, first);
  std::getline(lines, second);
  EXPECT_EQ(header[0], '#');
  EXPECT_EQ(first, "0 0 0 0 0 0 0 1");
  std::istringstream row(second);
  double t, tx, ty, tz, qx, qy, qz, qw;
  row >> t >> tx >> ty >> tz >> qx >> qy >> qz >> qw;
  EXPECT_DOUBLE_EQ(t, 0.5);
  EXPECT_TRUE(Eigen::Vector3d(tx, ty, tz).isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_NEAR(std::abs(qz), std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(std::abs(qw), std::sqrt(0.5), 1e-9);

  FrameFolderCamera cam;
  cam.intrinsics = geometry::PinholeIntrinsics::from_horizontal_fov(640, 480, 1.2);
  cam.baseline_m = 0.061;
  cam.mode = "stereo";
  write_camera_yaml(dir / "camera.yaml", cam);
  const std::string yaml = slurp(dir / "camera.yaml");
  for (const char* key : {"mode: stereo", "width: 640", "height: 480", "fx: ", "fy: ", "cx: ", "cy: ", "baseline: 0.061",
                          "depth_scale: 1000"}) {
    EXPECT_NE(yaml.find(key), std::string::npos) << key;
  }
  EXPECT_EQ(frame_file_name(42), "000042.png");
  EXPECT_THROW(write_tum_poses(dir / "bad.txt", {0.0}, {}), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.txt"));
  std::filesystem::remove_all(dir);
}

TEST(FrameFolder, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "vbic_frame_folder_rejects";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto camera_with = [](auto change) {
    FrameFolderCamera c{geometry::PinholeIntrinsics::from_horizontal_fov(64, 48, 1.0), 0.05, 1000.0, "stereo"};
    change(c);
    return c;
  };
  const geometry::Posed I = geometry::Posed::Identity();
  geometry::Posed nan_pose = I, scaled = I, far = I;
  nan_pose.translation().x() = kNaN;
  scaled.linear() *= 2.0;
  far.translation().y() = kHuge;
  const auto yaml = dir / "camera.yaml";
  const auto poses = dir / "poses.txt";
  vbic::testing::expect_all_rejected({
      {"frame -1", [] { (void)frame_file_name(-1); }, "frame"},
      {"intrinsics fx NaN", [&] { write_camera_yaml(yaml, camera_with([&](auto& c) { c.intrinsics.fx = kNaN; })); }, "fx"},
      {"baseline NaN", [&] { write_camera_yaml(yaml, camera_with([&](auto& c) { c.baseline_m = kNaN; })); }, "baseline_m"},
      {"baseline -1", [&] { write_camera_yaml(yaml, camera_with([](auto& c) { c.baseline_m = -1; })); }, "baseline_m"},
      {"depth scale 0", [&] { write_camera_yaml(yaml, camera_with([](auto& c) { c.depth_scale = 0; })); }, "depth_scale"},
      {"depth scale inf", [&] { write_camera_yaml(yaml, camera_with([&](auto& c) { c.depth_scale = kInf; })); }, "depth_scale"},
      {"mode bogus", [&] { write_camera_yaml(yaml, camera_with([](auto& c) { c.mode = "bogus"; })); }, "mode"},
      {"mode with a line break", [&] { write_camera_yaml(yaml, camera_with([](auto& c) { c.mode = "mono\nfx: 1"; })); }, "mode"},
      {"sizes differ", [&] { write_tum_poses(poses, {0.0, 1.0}, {I}); }, "2 times for 1 poses"},
      {"time NaN", [&] { write_tum_poses(poses, {kNaN}, {I}); }, "time 0"},
      {"time inf", [&] { write_tum_poses(poses, {0.0, kInf}, {I, I}); }, "time 1"},
      {"pose NaN", [&] { write_tum_poses(poses, {0.0, 1.0}, {I, nan_pose}); }, "pose 1"},
      {"pose not a rotation", [&] { write_tum_poses(poses, {0.0}, {scaled}); }, "pose 0"},
  });
  EXPECT_FALSE(std::filesystem::exists(yaml));
  EXPECT_FALSE(std::filesystem::exists(poses));
  // Huge but finite values are written as they are, and no poses is a file with its header.
  EXPECT_NO_THROW(write_tum_poses(poses, {kHuge}, {far}));
  EXPECT_NO_THROW(write_tum_poses(poses, {}, {}));
  EXPECT_EQ(frame_file_name(2147483647), "2147483647.png");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vbic::io
