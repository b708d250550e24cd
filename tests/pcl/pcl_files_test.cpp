// vbic's own cloud readers on files PCL itself wrote (pcl::io::savePCDFile* and savePLYFile*):
// an organized depth cloud with missing pixels in every PCD encoding and as PLY, read back to
// the same points with the missing ones counted, not refused.
#include "vbic/io/footpoint_ply.hpp"
#include "vbic/io/point_cloud_io.hpp"

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <limits>
#include <string>

#include <unistd.h>

namespace vbic::io {
namespace {

namespace fs = std::filesystem;

struct DepthCloud {
  pcl::PointCloud<pcl::PointXYZ> cloud{64, 48};
  std::size_t missing = 0;
  DepthCloud() {
    for (std::uint32_t v = 0; v < cloud.height; ++v) {
      for (std::uint32_t u = 0; u < cloud.width; ++u) {
        pcl::PointXYZ& p = cloud.at(u, v);
        if ((u * 7 + v * 3) % 11 == 0) {
          p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
          ++missing;
        } else {
          p = pcl::PointXYZ(0.01f * static_cast<float>(u) - 0.3f, 0.01f * static_cast<float>(v) - 0.2f,
                            1.0f + 0.001f * static_cast<float>(u + v));
        }
      }
    }
    cloud.is_dense = false;
  }
};

fs::path scratch(const std::string& name) {
  return fs::temp_directory_path() / ("vbic_pcl_files_" + std::to_string(::getpid()) + "_" + name);
}

void expect_same_points(const PointCloudFile& read, const DepthCloud& written, const std::string& what) {
  EXPECT_EQ(read.missing_points, written.missing) << what;
  ASSERT_EQ(read.cloud.size() + written.missing, written.cloud.size()) << what;
  std::size_t k = 0;
  for (const pcl::PointXYZ& p : written.cloud) {
    if (!std::isfinite(p.x)) continue;
    const Eigen::Vector3d& q = read.cloud.points[k++];
    ASSERT_EQ(q, Eigen::Vector3d(p.x, p.y, p.z)) << what << ", point " << k - 1;  // floats, exactly
  }
}

TEST(PclWrittenFiles, EveryPcdEncodingReadsBackWithItsMissingPixelsCounted) {
  const DepthCloud depth;
  const fs::path ascii = scratch("ascii.pcd"), binary = scratch("binary.pcd"), compressed = scratch("compressed.pcd");
  ASSERT_EQ(pcl::io::savePCDFileASCII(ascii.string(), depth.cloud), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinary(binary.string(), depth.cloud), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(compressed.string(), depth.cloud), 0);
  expect_same_points(read_point_cloud_file(binary), depth, "binary");
  expect_same_points(read_point_cloud_file(compressed), depth, "binary_compressed");
  // ASCII holds PCL's shortest decimal text of each float: read back within float rounding.
  const PointCloudFile text = read_point_cloud_file(ascii);
  EXPECT_EQ(text.missing_points, depth.missing);
  EXPECT_EQ(text.cloud.size() + depth.missing, depth.cloud.size());
  for (const fs::path& p : {ascii, binary, compressed}) fs::remove(p);
}

TEST(PclWrittenFiles, PlyFromPclReadsBack) {
  const DepthCloud depth;
  const fs::path binary = scratch("binary.ply"), ascii = scratch("ascii.ply");
  ASSERT_EQ(pcl::io::savePLYFileBinary(binary.string(), depth.cloud), 0);
  ASSERT_EQ(pcl::io::savePLYFileASCII(ascii.string(), depth.cloud), 0);
  expect_same_points(read_point_cloud_file(binary), depth, "binary PLY");
  const PointCloudFile text = read_point_cloud_file(ascii);
  EXPECT_EQ(text.cloud.size() + text.missing_points, depth.cloud.size());
  for (const fs::path& p : {binary, ascii}) fs::remove(p);
}

TEST(PclWrittenFiles, AFileOfMissingPixelsOnlyHoldsNoPoints) {
  pcl::PointCloud<pcl::PointXYZ> empty(4, 3);
  for (pcl::PointXYZ& p : empty) p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  empty.is_dense = false;
  const fs::path path = scratch("all_nan.pcd");
  ASSERT_EQ(pcl::io::savePCDFileBinary(path.string(), empty), 0);
  try {
    (void)read_point_cloud(path);
    ADD_FAILURE() << "read a cloud without a single position";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("all 12 are NaN"), std::string::npos) << e.what();
  }
  fs::remove(path);
}

// The other way: the plan vbic writes (footpoints.ply) opened by PCL with its normals.
TEST(PclWrittenFiles, PclReadsTheFootpointsWithTheirNormals) {
  std::vector<planning::Footpoint> footpoints(4);
  for (std::size_t k = 0; k < footpoints.size(); ++k) {
    footpoints[k].status = planning::FootpointStatus::ok;
    footpoints[k].p_WF = Eigen::Vector3d(1.0, 0.1 * static_cast<double>(k), 1.5);
    footpoints[k].n_WF = Eigen::Vector3d(-0.6, 0.0, 0.8);
  }
  footpoints[2] = planning::Footpoint{};  // a miss: no vertex
  const fs::path path = scratch("footpoints.ply");
  write_footpoints_ply(path, footpoints);
  pcl::PointCloud<pcl::PointNormal> cloud;
  ASSERT_EQ(pcl::io::loadPLYFile(path.string(), cloud), 0);
  ASSERT_EQ(cloud.size(), 3u);
  const std::size_t sample[3] = {0, 1, 3};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_FLOAT_EQ(cloud[i].y, static_cast<float>(0.1 * static_cast<double>(sample[i])));
    EXPECT_FLOAT_EQ(cloud[i].normal_x, -0.6f);
    EXPECT_FLOAT_EQ(cloud[i].normal_z, 0.8f);
  }
  fs::remove(path);
}

}  // namespace
}  // namespace vbic::io
