#include "vbic/geometry/point_cloud.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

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

TEST(PointCloud, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const auto cloud = [](Eigen::Vector3d bad) { return PointCloud{{{0, 0, 0}, {1, 1, 1}, bad}}; };
  vbic::testing::expect_all_rejected({
      {"empty", [] { validate_point_cloud(PointCloud{}, "scan"); }, "scan: expected at least one point"},
      {"NaN", [&] { validate_point_cloud(cloud({kNaN, 0, 0}), "scan"); }, "point 2"},
      {"inf", [&] { validate_point_cloud(cloud({0, -kInf, 0}), "scan"); }, "point 2"},
      {"1e300", [&] { validate_point_cloud(cloud({0, 0, kHuge}), "scan"); }, "point 2"},
      {"just beyond the bound", [&] { validate_point_cloud(cloud({0, 0, 1.000001 * kMaxCoordinate_m})); }, "bound"},
      {"bounds of empty", [] { (void)bounds_of(PointCloud{}); }, "non-empty"},
      {"bounds of NaN", [&] { (void)bounds_of(cloud({kNaN, 0, 0})); }, "point 2"},
      {"bounds of inf", [&] { (void)bounds_of(cloud({0, kInf, 0})); }, "point 2"},
  });
  // The bound itself and huge-but-finite bounds are fine: bounds_of only needs finite numbers.
  EXPECT_NO_THROW(validate_point_cloud(cloud({0, 0, kMaxCoordinate_m})));
  EXPECT_EQ(bounds_of(cloud({0, 0, kHuge})).max.z(), kHuge);
}

}  // namespace
}  // namespace vbic::geometry
