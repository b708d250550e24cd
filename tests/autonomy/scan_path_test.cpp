#include "vbic/autonomy/scan_path.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>

namespace vbic::autonomy {
namespace {

geometry::Posed camera_mount() {
  geometry::Posed X_BC = geometry::Posed::Identity();
  X_BC.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  X_BC.translation() = Eigen::Vector3d(0.15, 0, 0.08);
  return X_BC;
}

TEST(ScanPath, ViewpointsFaceTheBoxAtTheStandoffOnTheStartsSide) {
  const Eigen::Vector3d c(2.0, 1.0, 1.5), size(0.4, 0.6, 0.8);
  ScanParams p;
  p.standoff_m = 1.0;
  p.arc_deg = 90;
  p.passes = 2;
  const geometry::Posed X_BC = camera_mount();
  geometry::Posed X_BE = geometry::Posed::Identity();
  X_BE.translation().x() = 0.55;
  const ScanPlan plan = plan_scan(c, size, Eigen::Vector3d(0, 1, 0.3), X_BC, X_BE, p);
  ASSERT_GE(plan.X_WB.size(), 4u);
  const double half_footprint = 0.5 * size.head<2>().norm();
  double min_azimuth = 1e9, max_azimuth = -1e9;
  for (const geometry::Posed& X_WB : plan.X_WB) {
    const geometry::Posed X_WC = X_WB * X_BC;
    const Eigen::Vector3d to_centre = c - X_WC.translation();
    // The optical axis points at the box's vertical centre line, level.
    const Eigen::Vector3d z_C = X_WC.linear().col(2);
    EXPECT_NEAR(z_C.z(), 0.0, 1e-12);
    EXPECT_NEAR(z_C.head<2>().normalized().dot(to_centre.head<2>().normalized()), 1.0, 1e-9);
    EXPECT_NEAR(to_centre.head<2>().norm(), p.standoff_m + half_footprint, 1e-9);
    // Azimuth of the viewpoint around the box, from the start's side (−x of the box).
    const Eigen::Vector2d v = -to_centre.head<2>();
    const double azimuth = std::atan2(-v.y(), -v.x());
    min_azimuth = std::min(min_azimuth, azimuth);
    max_azimuth = std::max(max_azimuth, azimuth);
    EXPECT_GE(X_WB.translation().z(), p.min_height_m);
  }
  // Centred on the start's side (−x from the box) over the arc.
  EXPECT_NEAR(max_azimuth - min_azimuth, p.arc_deg * std::numbers::pi / 180, 1e-9);
  EXPECT_NEAR(0.5 * (max_azimuth + min_azimuth), 0.0, 1e-9);
  // The source starts at the first viewpoint's tool pose and ends at the last.
  EXPECT_TRUE(plan.source(0).X_WD.isApprox(plan.X_WB.front() * X_BE, 1e-9));
  EXPECT_TRUE(plan.source(plan.duration_s + 1).X_WD.isApprox(plan.X_WB.back() * X_BE, 1e-9));
  EXPECT_GT(plan.duration_s, 0);
}

TEST(ScanPath, RejectsAStartInsideTheBoxAndBadParameters) {
  const geometry::Posed I = geometry::Posed::Identity();
  EXPECT_THROW((void)plan_scan(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(0.1, 0, 0), I, I, {}),
               std::invalid_argument);
  ScanParams bad;
  bad.passes = 0;
  EXPECT_THROW((void)plan_scan(Eigen::Vector3d(2, 0, 1), Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(0, 0, 0), I, I, bad),
               std::invalid_argument);
  EXPECT_THROW((void)chain_ramps({I}, 0.1, 0.1), std::invalid_argument);
}

}  // namespace
}  // namespace vbic::autonomy
