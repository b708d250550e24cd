#include "vbic/geometry/pinhole_camera.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <unsupported/Eigen/AutoDiff>

#include <numbers>
#include <limits>
#include <random>
#include <stdexcept>

namespace vbic::geometry {
namespace {

PinholeIntrinsics test_intrinsics() {
  PinholeIntrinsics k;
  k.fx = 520.0;
  k.fy = 515.0;
  k.cx = 319.3;
  k.cy = 241.7;
  k.width = 640;
  k.height = 480;
  return k;
}

TEST(PinholeIntrinsics, ProjectUnprojectRoundTrip) {
  const PinholeIntrinsics k = test_intrinsics();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d p_C(uni(rng), uni(rng), 0.5 + 3.0 * (uni(rng) + 1.0));
    const Eigen::Vector2d uv = k.project(p_C);
    const Eigen::Vector3d back = k.unproject(uv.x(), uv.y(), p_C.z());
    EXPECT_LT((back - p_C).norm(), 1e-12);
  }
}

TEST(PinholeIntrinsics, OpticalAxisHitsPrincipalPointAndAxesPointRightAndDown) {
  const PinholeIntrinsics k = test_intrinsics();
  const Eigen::Vector2d centre = k.project(Eigen::Vector3d(0, 0, 2));
  EXPECT_DOUBLE_EQ(centre.x(), k.cx);
  EXPECT_DOUBLE_EQ(centre.y(), k.cy);
  // x_C right: u grows; y_C down: v grows.
  EXPECT_GT(k.project(Eigen::Vector3d(0.1, 0, 2)).x(), k.cx);
  EXPECT_GT(k.project(Eigen::Vector3d(0, 0.1, 2)).y(), k.cy);
  EXPECT_DOUBLE_EQ(k.project(Eigen::Vector3d(0.1, 0, 2)).x(), k.cx + k.fx * 0.05);
}

TEST(PinholeIntrinsics, ProjectWorksWithAutoDiff) {
  using Ad = Eigen::AutoDiffScalar<Eigen::Vector3d>;
  const PinholeIntrinsics k = test_intrinsics();
  Eigen::Vector3<Ad> p_C(Ad(0.2, 3, 0), Ad(-0.1, 3, 1), Ad(2.0, 3, 2));
  const Eigen::Vector2<Ad> uv = k.project(p_C);
  // du/dx = fx/z, du/dz = −fx x/z².
  EXPECT_DOUBLE_EQ(uv.x().derivatives()(0), k.fx / 2.0);
  EXPECT_DOUBLE_EQ(uv.x().derivatives()(2), -k.fx * 0.2 / 4.0);
  EXPECT_DOUBLE_EQ(uv.y().derivatives()(1), k.fy / 2.0);
}

TEST(PinholeIntrinsics, FromHorizontalFovSpansTheImageEdgeToEdge) {
  const double hfov = 60.0 * std::numbers::pi / 180.0;
  const PinholeIntrinsics k = PinholeIntrinsics::from_horizontal_fov(640, 480, hfov);
  EXPECT_DOUBLE_EQ(k.cx, 319.5);
  EXPECT_DOUBLE_EQ(k.cy, 239.5);
  EXPECT_DOUBLE_EQ(k.fx, k.fy);
  EXPECT_NEAR(k.horizontal_fov(), hfov, 1e-12);
  // A ray at hfov/2 from the axis lands on the left/right image edge, u = −½ and W − ½.
  const double x = std::tan(0.5 * hfov);
  EXPECT_NEAR(k.project(Eigen::Vector3d(x, 0, 1)).x(), 639.5, 1e-9);
  EXPECT_NEAR(k.project(Eigen::Vector3d(-x, 0, 1)).x(), -0.5, 1e-9);
  EXPECT_TRUE(k.contains(-0.5, -0.5));
  EXPECT_FALSE(k.contains(639.5, 0.0));
  EXPECT_THROW((void)PinholeIntrinsics::from_horizontal_fov(640, 480, 0.0), std::invalid_argument);
  EXPECT_THROW((void)PinholeIntrinsics::from_horizontal_fov(0, 480, 1.0), std::invalid_argument);
}

TEST(PinholeIntrinsics, ValidateNamesTheBadField) {
  PinholeIntrinsics k = test_intrinsics();
  EXPECT_NO_THROW(k.validate());
  k.fy = -1.0;
  try {
    k.validate();
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fy"), std::string::npos) << e.what();
  }
  k = test_intrinsics();
  k.height = 0;
  EXPECT_THROW(k.validate(), std::invalid_argument);
  k = test_intrinsics();
  k.cx = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(k.validate(), std::invalid_argument);
}

TEST(LookAtCameraPose, LookingAlongWorldXGivesTheDocumentedAxes) {
  const Eigen::Isometry3d X_WC = look_at_camera_pose(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(5, 2, 3));
  EXPECT_TRUE(X_WC.linear().col(0).isApprox(-Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(X_WC.linear().col(1).isApprox(-Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE(X_WC.linear().col(2).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(X_WC.linear().determinant(), 1.0, 1e-12);
  EXPECT_TRUE(X_WC.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
}

TEST(LookAtCameraPose, TargetProjectsOnThePrincipalPointAndUpIsUpInTheImage) {
  const PinholeIntrinsics k = test_intrinsics();
  const Eigen::Vector3d p_WT(0.3, -0.2, 0.1);
  const Eigen::Isometry3d X_WC = look_at_camera_pose(Eigen::Vector3d(-1.0, 1.5, 2.0), p_WT);
  const Eigen::Vector2d uv = k.project(X_WC.inverse() * p_WT);
  EXPECT_NEAR(uv.x(), k.cx, 1e-9);
  EXPECT_NEAR(uv.y(), k.cy, 1e-9);
  // A point above the target appears higher in the image (smaller v).
  EXPECT_LT(k.project(X_WC.inverse() * (p_WT + Eigen::Vector3d(0, 0, 0.1))).y(), k.cy);
  EXPECT_THROW((void)look_at_camera_pose(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 1)), std::invalid_argument);
  EXPECT_THROW((void)look_at_camera_pose(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()), std::invalid_argument);
}

TEST(PinholeCamera, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const PinholeIntrinsics good = PinholeIntrinsics::from_horizontal_fov(64, 48, 1.0);
  const auto with = [&](auto change) {
    PinholeIntrinsics k = good;
    change(k);
    return k;
  };
  const Eigen::Vector3d p(0, 0, 1), target(2, 0, 1), up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d nan3 = Eigen::Vector3d::Constant(kNaN), inf3(kInf, 0, 0), huge3(kHuge, 0, 0);
  vbic::testing::expect_all_rejected({
      {"width 0", [&] { with([](auto& k) { k.width = 0; }).validate(); }, "width"},
      {"height -1", [&] { with([](auto& k) { k.height = -1; }).validate(); }, "height"},
      {"fx NaN", [&] { with([&](auto& k) { k.fx = kNaN; }).validate(); }, "fx"},
      {"fx inf", [&] { with([&](auto& k) { k.fx = kInf; }).validate(); }, "fx"},
      {"fx 0", [&] { with([](auto& k) { k.fx = 0; }).validate(); }, "fx"},
      {"fy -1", [&] { with([](auto& k) { k.fy = -1; }).validate(); }, "fy"},
      {"cx NaN", [&] { with([&](auto& k) { k.cx = kNaN; }).validate(); }, "cx"},
      {"cy -inf", [&] { with([&](auto& k) { k.cy = -kInf; }).validate(); }, "cy"},
      {"fov NaN", [&] { (void)PinholeIntrinsics::from_horizontal_fov(64, 48, kNaN); }, "hfov"},
      {"fov inf", [&] { (void)PinholeIntrinsics::from_horizontal_fov(64, 48, kInf); }, "hfov"},
      {"fov 0", [&] { (void)PinholeIntrinsics::from_horizontal_fov(64, 48, 0.0); }, "hfov"},
      {"fov pi", [&] { (void)PinholeIntrinsics::from_horizontal_fov(64, 48, std::numbers::pi); }, "hfov"},
      {"fov width 0", [&] { (void)PinholeIntrinsics::from_horizontal_fov(0, 48, 1.0); }, "width"},
      {"fov height -5", [&] { (void)PinholeIntrinsics::from_horizontal_fov(64, -5, 1.0); }, "height"},
      {"look_at p NaN", [&] { (void)look_at_camera_pose(nan3, target, up); }, "p_WC"},
      {"look_at p inf", [&] { (void)look_at_camera_pose(inf3, target, up); }, "p_WC"},
      {"look_at target NaN", [&] { (void)look_at_camera_pose(p, nan3, up); }, "p_W_target"},
      {"look_at up NaN", [&] { (void)look_at_camera_pose(p, target, nan3); }, "up_W"},
      {"look_at up zero", [&] { (void)look_at_camera_pose(p, target, Eigen::Vector3d::Zero()); }, "up_W"},
      {"look_at up huge", [&] { (void)look_at_camera_pose(p, target, Eigen::Vector3d(0, 0, kHuge)); }, "up_W"},
      {"look_at coincident", [&] { (void)look_at_camera_pose(p, p, up); }, "coincides"},
      {"look_at 1e300 apart", [&] { (void)look_at_camera_pose(p, huge3, up); }, "apart"},
      {"look_at parallel", [&] { (void)look_at_camera_pose(p, Eigen::Vector3d(0, 0, 5), up); }, "parallel"},
  });
}

}  // namespace
}  // namespace vbic::geometry
