#include "vbic/geometry/point_cloud.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace vbic::geometry {
namespace {

TEST(PointCloud, ValidationNamesTheProblem) {
  PointCloud c;
  EXPECT_THROW(validate_point_cloud(c), std::invalid_argument);
  EXPECT_THROW((void)bounds_of(c), std::invalid_argument);
  c.points = {{0, 0, 0}, {1, -2, 3}};
  EXPECT_NO_THROW(validate_point_cloud(c));
  const Bounds3 b = bounds_of(c);
  EXPECT_EQ(b.min, Eigen::Vector3d(0, -2, 0));
  EXPECT_EQ(b.max, Eigen::Vector3d(1, 0, 3));
  EXPECT_DOUBLE_EQ(b.diagonal(), std::sqrt(14.0));
  c.points[1].z() = std::numeric_limits<double>::infinity();
  try {
    validate_point_cloud(c, "scan");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("scan: point 1"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vbic::geometry
