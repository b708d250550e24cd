#include "vbic/planning/curve_plane.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <random>
#include <stdexcept>

namespace vbic::planning {
namespace {

void expect_right_handed_orthonormal(const CurvePlane& plane, const Eigen::Vector3d& n) {
  EXPECT_NEAR(plane.e1.norm(), 1.0, 1e-14);
  EXPECT_NEAR(plane.e2.norm(), 1.0, 1e-14);
  EXPECT_NEAR(plane.direction.norm(), 1.0, 1e-14);
  EXPECT_NEAR(plane.e1.dot(plane.e2), 0.0, 1e-14);
  EXPECT_NEAR(plane.e1.dot(n), 0.0, 1e-14);
  EXPECT_NEAR(plane.e2.dot(n), 0.0, 1e-14);
  EXPECT_LT((plane.direction - n).norm(), 1e-14);
  EXPECT_LT((plane.e1 - plane.e2.cross(n)).norm(), 1e-14);  // the construction
  EXPECT_LT((plane.e1.cross(plane.e2) - n).norm(), 1e-14);  // hence right-handed (e1, e2, n)
}

TEST(CurvePlane, RandomDirectionsGiveARightHandedOrthonormalBasis) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d d(g(rng), g(rng), g(rng));
    const Eigen::Vector3d o(g(rng), g(rng), g(rng));
    const CurvePlane plane = make_curve_plane(o, 3.0 * d);
    const Eigen::Vector3d n = d.normalized();
    expect_right_handed_orthonormal(plane, n);
    // e2 is the default up made orthogonal to n: it lies in span(U, n), on U's side.
    const Eigen::Vector3d u = std::abs(n.z()) > 0.9 ? Eigen::Vector3d::UnitY()
                                                    : Eigen::Vector3d::UnitZ();
    EXPECT_NEAR(plane.e2.dot(u.cross(n)), 0.0, 1e-12);
    EXPECT_GT(plane.e2.dot(u), 0.0);
    const Eigen::Vector2d xy(g(rng), g(rng));
    EXPECT_LT((plane.to_world(xy) - (o + xy.x() * plane.e1 + xy.y() * plane.e2)).norm(), 1e-14);
    EXPECT_NEAR((plane.to_world(xy) - o).dot(n), 0.0, 1e-12);
  }
}

TEST(CurvePlane, WallAndFloorDefaults) {
  // Facing a wall along +x: up is world z, and e1 = z × x = +y.
  const CurvePlane wall = make_curve_plane(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 0, 0));
  EXPECT_LT((wall.e2 - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
  EXPECT_LT((wall.e1 - Eigen::Vector3d::UnitY()).norm(), 1e-15);
  EXPECT_LT((wall.to_world({0.5, 0.25}) - Eigen::Vector3d(1, 2.5, 3.25)).norm(), 1e-15);
  // Looking down at a floor (|n·z| > 0.9): up falls back to world y.
  const CurvePlane floor = make_curve_plane(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -2));
  EXPECT_LT((floor.e2 - Eigen::Vector3d::UnitY()).norm(), 1e-15);
  expect_right_handed_orthonormal(floor, Eigen::Vector3d(0, 0, -1));
}

TEST(CurvePlane, ExplicitUpIsHonoured) {
  const Eigen::Vector3d n = Eigen::Vector3d(1, 1, 0).normalized();
  const CurvePlane plane = make_curve_plane(Eigen::Vector3d::Zero(), n, Eigen::Vector3d(0, 0, -5));
  EXPECT_LT((plane.e2 - Eigen::Vector3d(0, 0, -1)).norm(), 1e-15);
  expect_right_handed_orthonormal(plane, n);
  EXPECT_LT((plane.to_world_direction({1.0, 0.0}) - plane.e1).norm(), 1e-15);
}

TEST(CurvePlane, RejectsBadInputs) {
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  const double nan = std::nan("");
  EXPECT_THROW((void)make_curve_plane(Eigen::Vector3d(nan, 0, 0), x), std::invalid_argument);
  EXPECT_THROW((void)make_curve_plane(o, Eigen::Vector3d::Zero()), std::invalid_argument);
  EXPECT_THROW((void)make_curve_plane(o, Eigen::Vector3d(INFINITY, 0, 0)), std::invalid_argument);
  EXPECT_THROW((void)make_curve_plane(o, x, Eigen::Vector3d::Zero()), std::invalid_argument);
  EXPECT_THROW((void)make_curve_plane(o, x, Eigen::Vector3d(0, nan, 1)), std::invalid_argument);
  EXPECT_THROW((void)make_curve_plane(o, x, Eigen::Vector3d(-2, 1e-9, 0)), std::invalid_argument);
  try {
    (void)make_curve_plane(o, x, Eigen::Vector3d(3, 0, 0));
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not parallel"), std::string::npos) << e.what();
  }
}

TEST(CurvePlane, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const Eigen::Vector3d o(1, 0, 1), x = Eigen::Vector3d::UnitX();
  vbic::testing::expect_all_rejected({
      {"origin NaN", [&] { (void)make_curve_plane({kNaN, 0, 0}, x); }, "origin"},
      {"origin inf", [&] { (void)make_curve_plane({0, kInf, 0}, x); }, "origin"},
      {"origin 1e300", [&] { (void)make_curve_plane({0, 0, kHuge}, x); }, "origin"},
      {"direction NaN", [&] { (void)make_curve_plane(o, {kNaN, 0, 0}); }, "direction"},
      {"direction zero", [&] { (void)make_curve_plane(o, Eigen::Vector3d::Zero()); }, "direction"},
      {"direction 1e300", [&] { (void)make_curve_plane(o, {kHuge, 0, 0}); }, "direction"},
      {"up NaN", [&] { (void)make_curve_plane(o, x, Eigen::Vector3d(0, 0, kNaN)); }, "up"},
      {"up zero", [&] { (void)make_curve_plane(o, x, Eigen::Vector3d::Zero()); }, "up"},
      {"up 1e300", [&] { (void)make_curve_plane(o, x, Eigen::Vector3d(0, 0, kHuge)); }, "up"},
      {"up along direction", [&] { (void)make_curve_plane(o, x, Eigen::Vector3d(-3, 0, 0)); }, "parallel"},
  });
  // Directions of any finite length whose square is finite are fine.
  EXPECT_NEAR(make_curve_plane(o, {1e150, 0, 0}).direction.x(), 1.0, 1e-15);
  EXPECT_NEAR(make_curve_plane(o, {1e-150, 0, 0}).direction.x(), 1.0, 1e-15);
}

}  // namespace
}  // namespace vbic::planning
