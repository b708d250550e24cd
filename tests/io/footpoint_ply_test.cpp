// footpoints.ply: the footpoints with a position, read back by vbic's own PLY reader (and by
// PCL's, tests/pcl/pcl_files_test.cpp); a position out of bounds is refused with its index.
#include "vbic/io/footpoint_ply.hpp"

#include "vbic/io/point_cloud_io.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include <unistd.h>

namespace vbic::io {
namespace {

namespace fs = std::filesystem;

std::vector<planning::Footpoint> three_footpoints() {
  std::vector<planning::Footpoint> f(3);
  f[0].status = planning::FootpointStatus::ok;
  f[0].p_WF = Eigen::Vector3d(1.0, 0.25, 1.5);
  f[0].n_WF = Eigen::Vector3d(-1, 0, 0);
  f[0].normal_sigma_rad = 0.01;
  f[1].status = planning::FootpointStatus::miss;  // no position: no vertex
  f[2].status = planning::FootpointStatus::edge;  // a position without a trusted normal
  f[2].p_WF = Eigen::Vector3d(1.0, -0.5, 1.25);
  return f;
}

TEST(FootpointPly, WritesTheFootpointsWithAPosition) {
  const fs::path path = fs::temp_directory_path() / ("vbic_footpoints_" + std::to_string(::getpid()) + ".ply");
  write_footpoints_ply(path, three_footpoints());
  const geometry::PointCloud back = read_point_cloud(path);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back.points[0], Eigen::Vector3d(1.0, 0.25, 1.5));
  EXPECT_EQ(back.points[1], Eigen::Vector3d(1.0, -0.5, 1.25));
  fs::remove(path);
}

TEST(FootpointPly, RejectsAPositionBeyondAMillionMetres) {
  std::vector<planning::Footpoint> f = three_footpoints();
  f[2].p_WF.x() = 3e6;
  const fs::path path = fs::temp_directory_path() / ("vbic_footpoints_far_" + std::to_string(::getpid()) + ".ply");
  try {
    write_footpoints_ply(path, f);
    ADD_FAILURE() << "wrote a footpoint 3e6 m out";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("footpoint 2"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(path)) << "nothing half-written";
}

}  // namespace
}  // namespace vbic::io
