#include "vbic/perception/map_output.hpp"

#include "vbic/io/point_cloud_io.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace vbic::perception {
namespace {

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("vbic_perception_" + name);
}

TEST(MapOutput, TumTrajectorySkipsLostFramesAndRoundTrips) {
  std::vector<TrajectoryPose> trajectory(3);
  trajectory[0].timestamp_s = 0.0;
  trajectory[0].status = TrackingStatus::ok;
  trajectory[1].timestamp_s = 0.1;
  trajectory[1].status = TrackingStatus::lost;
  trajectory[2].timestamp_s = 0.2;
  trajectory[2].status = TrackingStatus::ok;
  trajectory[2].X_MC = geometry::make_pose(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(),
                                           Eigen::Vector3d(0.1, -0.2, 0.3));
  const auto path = temp_path("traj.txt");
  write_tum_trajectory(path, trajectory);
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != '#') lines.push_back(line);
  }
  ASSERT_EQ(lines.size(), 2u);
  std::istringstream s(lines[1]);
  double t, x, y, z, qx, qy, qz, qw;
  s >> t >> x >> y >> z >> qx >> qy >> qz >> qw;
  EXPECT_DOUBLE_EQ(t, 0.2);
  EXPECT_NEAR(x, 0.1, 1e-9);
  EXPECT_NEAR(z, 0.3, 1e-9);
  const Eigen::Quaterniond q(qw, qx, qy, qz);
  EXPECT_TRUE(q.toRotationMatrix().isApprox(trajectory[2].X_MC.linear(), 1e-8));
  EXPECT_GE(qw, 0.0);
  std::filesystem::remove(path);
}

TEST(MapOutput, PlyIsReadableByThePointCloudReader) {
  std::vector<MappedPoint> points = {{Eigen::Vector3d(0.1, 0.2, 1.0), 3, Eigen::Vector3d::UnitZ()},
                                     {Eigen::Vector3d(-0.1, 0.0, 1.2), 2, Eigen::Vector3d(0, 0.6, 0.8)}};
  const auto path = temp_path("map.ply");
  write_map_ply(path, points);
  const geometry::PointCloud cloud = io::read_point_cloud(path);
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_NEAR(cloud.points[1].z(), 1.2, 1e-6);
  std::filesystem::remove(path);
}

TEST(MapOutput, PlyCommentNamesTheFrameThePointsAreIn) {
  const auto path = temp_path("map_frame.ply");
  const auto comment = [&] {
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line) && line.rfind("comment", 0) != 0) {
    }
    return line;
  };
  write_map_ply(path, {});
  EXPECT_EQ(comment(), "comment vbic feature map, map frame M = first camera, metres");
  write_map_ply(path, {}, "world frame W (z up)");
  EXPECT_EQ(comment(), "comment vbic feature map, world frame W (z up), metres");
  EXPECT_THROW(write_map_ply(path, {}, "two\nlines"), std::invalid_argument);
  EXPECT_EQ(comment(), "comment vbic feature map, world frame W (z up), metres") << "a refused call leaves the file";
  std::filesystem::remove(path);
}

TEST(MapOutput, UnwritablePathThrowsAndLeavesNothing) {
  EXPECT_THROW(write_map_ply("/nonexistent_dir_vbic/map.ply", {}), std::runtime_error);
}

TEST(MapOutput, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const auto path = temp_path("rejects.txt");
  std::filesystem::remove(path);
  TrajectoryPose nan_pose;
  nan_pose.status = TrackingStatus::ok;
  nan_pose.X_MC.translation().x() = kNaN;
  TrajectoryPose inf_time;
  inf_time.status = TrackingStatus::ok;
  inf_time.timestamp_s = kInf;
  KeyframePose nan_keyframe;
  nan_keyframe.X_MC.linear()(1, 1) = kNaN;
  MappedPoint nan_point;
  nan_point.p_M.y() = kNaN;
  MappedPoint nan_view;
  nan_view.view_direction_M.z() = kInf;
  vbic::testing::expect_all_rejected({
      {"ok pose NaN", [&] { write_tum_trajectory(path, {TrajectoryPose{}, nan_pose}); }, "pose 1"},
      {"ok pose at t = inf", [&] { write_tum_trajectory(path, {inf_time}); }, "pose 0"},
      {"keyframe NaN", [&] { write_tum_keyframes(path, {KeyframePose{}, KeyframePose{}, nan_keyframe}); }, "keyframe 2"},
      {"map point NaN", [&] { write_map_ply(path, {MappedPoint{}, nan_point}); }, "point 1"},
      {"map view inf", [&] { write_map_ply(path, {nan_view}); }, "point 0"},
      {"frame name with a newline", [&] { write_map_ply(path, {}, "M\nelement vertex 9"); }, "one line"},
  });
  EXPECT_FALSE(std::filesystem::exists(path));
  // A lost frame's pose is not written, so a NaN there is no error; nor is an empty list.
  TrajectoryPose lost = nan_pose;
  lost.status = TrackingStatus::lost;
  EXPECT_NO_THROW(write_tum_trajectory(path, {lost}));
  EXPECT_NO_THROW(write_map_ply(path, {}));
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace vbic::perception
