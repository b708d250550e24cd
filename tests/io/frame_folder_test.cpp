#include "vbic/io/frame_folder.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace vbic::io
