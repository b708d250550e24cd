#include "vbic/autonomy/scan_path.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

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

TEST(ScanPath, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const Eigen::Vector3d c(2, 0, 1), size(0.6, 0.6, 0.6), start(0, 0, 0.3);
  const geometry::Posed X_BC = camera_mount(), X_BE = geometry::Posed::Identity();
  const auto plan_with = [&](auto change) {
    return [=] {
      ScanParams p;
      change(p);
      (void)plan_scan(c, size, start, X_BC, X_BE, p);
    };
  };
  const auto plan = [&](Eigen::Vector3d centre, Eigen::Vector3d box, Eigen::Vector3d from, geometry::Posed mount) {
    return [=] { (void)plan_scan(centre, box, from, mount, X_BE, ScanParams{}); };
  };
  geometry::Posed nan_mount = X_BC;
  nan_mount.translation().x() = kNaN;
  vbic::testing::expect_all_rejected({
      {"standoff NaN", plan_with([&](auto& p) { p.standoff_m = kNaN; }), "standoff_m"},
      {"standoff 1e300", plan_with([&](auto& p) { p.standoff_m = kHuge; }), "standoff_m"},
      {"speed 0", plan_with([](auto& p) { p.speed_mps = 0; }), "speed_mps"},
      {"angular speed inf", plan_with([&](auto& p) { p.angular_speed_radps = kInf; }), "angular_speed_radps"},
      {"spacing -1", plan_with([](auto& p) { p.waypoint_spacing_deg = -1; }), "waypoint_spacing_deg"},
      {"spacing 1e-300 (the count overflows an int)", plan_with([](auto& p) { p.waypoint_spacing_deg = 1e-300; }), "viewpoints"},
      {"arc 400", plan_with([](auto& p) { p.arc_deg = 400; }), "arc_deg"},
      {"passes 0", plan_with([](auto& p) { p.passes = 0; }), "passes"},
      {"passes 2^31-1", plan_with([](auto& p) { p.passes = 2147483647; }), "passes"},
      {"min height NaN", plan_with([&](auto& p) { p.min_height_m = kNaN; }), "min_height_m"},
      {"box NaN", plan({kNaN, 0, 1}, size, start, X_BC), "box"},
      {"box size 0", plan(c, {0.6, 0, 0.6}, start, X_BC), "box"},
      {"box 1e300 away", plan({kHuge, 0, 1}, size, start, X_BC), "box's centre"},
      {"box 1e300 wide", plan(c, {kHuge, 0.6, 0.6}, start, X_BC), "box's size"},
      {"start inside", plan(c, size, c, X_BC), "outside the box's footprint"},
      {"start NaN", plan(c, size, {kNaN, 0, 0}, X_BC), "start"},
      {"start 1e300", plan(c, size, {-kHuge, 0, 0}, X_BC), "p_W_start"},
      {"mount NaN", plan(c, size, start, nan_mount), "X_BC"},
      {"chain of one", [] { (void)chain_ramps({geometry::Posed::Identity()}, 0.1, 0.1); }, "at least 2"},
      {"chain speed NaN", [] { (void)chain_ramps({geometry::Posed::Identity(), geometry::Posed::Identity()}, kNaN, 0.1); }, "speeds"},
  });
}

}  // namespace
}  // namespace vbic::autonomy
