// The PCL adapter against a cloud of known truth: a depth camera's organized cloud of a wall
// x = 1 with missing pixels in, the wall's footpoints and normals back, non-ok samples as NaN.
#include "vbic/pcl/cloud_adapter.hpp"

#include "vbic/planning/directed_projection.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace vbic::pcl_adapter {
namespace {

// A 120 × 90 organized cloud of the wall x = 1 (0.6 m × 0.45 m around y = 0, z = 1.5), with
// every seventh pixel missing (NaN) as a depth camera leaves them, and 0.2 mm of noise.
template <class PointT>
::pcl::PointCloud<PointT> organized_wall(std::size_t& missing) {
  ::pcl::PointCloud<PointT> cloud(120, 90);
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 2e-4f);
  missing = 0;
  for (std::uint32_t v = 0; v < cloud.height; ++v) {
    for (std::uint32_t u = 0; u < cloud.width; ++u) {
      PointT& p = cloud.at(u, v);
      if ((u + 3 * v) % 7 == 0) {
        p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
        ++missing;
        continue;
      }
      p.x = 1.0f + noise(rng);
      p.y = -0.3f + 0.005f * static_cast<float>(u);
      p.z = 1.275f + 0.005f * static_cast<float>(v);
    }
  }
  cloud.is_dense = false;
  return cloud;
}

TEST(CloudAdapter, DropsAndCountsTheMissingPixelsOfAnOrganizedCloud) {
  std::size_t missing = 0;
  const auto wall = organized_wall<::pcl::PointXYZ>(missing);
  const ConvertedCloud converted = from_pcl(wall);
  EXPECT_EQ(converted.dropped_non_finite, missing);
  EXPECT_EQ(converted.cloud.size() + missing, wall.size());
  // Order kept: the first finite pixel is (1, 0) of row 0.
  EXPECT_NEAR(converted.cloud.points.front().y(), -0.295, 1e-6);
  // Any point type with x, y, z: a coloured one gives the same points.
  const ConvertedCloud coloured = from_pcl(organized_wall<::pcl::PointXYZRGB>(missing));
  ASSERT_EQ(coloured.cloud.size(), converted.cloud.size());
  EXPECT_EQ(coloured.cloud.points.back(), converted.cloud.points.back());
}

TEST(CloudAdapter, TheWallsFootpointsComeBackOnItWithItsNormal) {
  std::size_t missing = 0;
  const ConvertedCloud map = from_pcl(organized_wall<::pcl::PointXYZ>(missing));
  const planning::DirectedProjector projector(map.cloud, Eigen::Vector3d::UnitX());
  std::vector<Eigen::Vector3d> starts;
  for (int k = 0; k < 10; ++k) starts.emplace_back(0.5, -0.2 + 0.04 * k, 1.5);
  starts.emplace_back(0.5, 3.0, 1.5);  // off the wall: no footpoint
  const FootpointCloud plan = to_pcl(projector.project(starts));
  ASSERT_EQ(plan.points.size(), starts.size());
  ASSERT_EQ(plan.status.size(), starts.size());
  EXPECT_FALSE(plan.points.is_dense);
  for (std::size_t k = 0; k + 1 < starts.size(); ++k) {
    ASSERT_EQ(plan.status[k], planning::FootpointStatus::ok) << k;
    const ::pcl::PointNormal& q = plan.points[k];
    EXPECT_NEAR(q.x, 1.0, 5e-4);
    EXPECT_NEAR(q.y, starts[k].y(), 1e-6);  // on its ray
    EXPECT_LT(std::acos(std::min(1.0f, -q.normal_x)), 1.0 * M_PI / 180.0);
    EXPECT_GT(q.curvature, 0.0f);  // the normal's σ
  }
  EXPECT_NE(plan.status.back(), planning::FootpointStatus::ok);
  EXPECT_TRUE(std::isnan(plan.points.back().x));
}

TEST(CloudAdapter, RejectsAPointBeyondAMillionMetres) {
  ::pcl::PointCloud<::pcl::PointXYZ> cloud;
  cloud.push_back(::pcl::PointXYZ(0, 0, 0));
  cloud.push_back(::pcl::PointXYZ(2e6f, 0, 0));
  try {
    (void)from_pcl(cloud);
    ADD_FAILURE() << "accepted a point 2e6 m out";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("point 1"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vbic::pcl_adapter
