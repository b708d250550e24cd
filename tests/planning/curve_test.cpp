#include "vbic/planning/curve.hpp"
#include "vbic/geometry/point_cloud.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

namespace vbic::planning {
namespace {

constexpr double kPi = std::numbers::pi;

std::vector<std::unique_ptr<Curve>> all_kinds() {
  std::vector<std::unique_ptr<Curve>> curves;
  curves.push_back(make_line(0.5));
  curves.push_back(make_circle(0.2));
  curves.push_back(make_ellipse(0.3, 0.1));
  curves.push_back(make_lemniscate(0.3));
  curves.push_back(make_raster(0.4, 0.3, 5));
  curves.push_back(make_polyline({{0.0, 0.0}, {0.1, 0.05}, {0.1, 0.2}, {-0.3, 0.1}}));
  return curves;
}

template <typename F>
void expect_throws_with(F&& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "expected std::invalid_argument mentioning '" << needle << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Curve, TangentsMatchCentralDifferencesForEveryKind) {
  std::mt19937 rng(7);
  for (const auto& curve : all_kinds()) {
    std::uniform_real_distribution<double> theta(curve->theta_begin(), curve->theta_end());
    constexpr double h = 1e-6;
    int checked = 0;
    while (checked < 200) {
      const double t = theta(rng);
      if (t - 2 * h < curve->theta_begin() || t + 2 * h > curve->theta_end()) continue;
      // Skip polyline kinks: the one-sided tangents differ there, the central difference mixes.
      const Eigen::Vector2d left = curve->tangent(t - 2 * h);
      if ((left - curve->tangent(t + 2 * h)).norm() > 1e-3 * left.norm()) continue;
      const Eigen::Vector2d numeric = (curve->point(t + h) - curve->point(t - h)) / (2 * h);
      EXPECT_LT((numeric - curve->tangent(t)).norm(), 1e-7) << curve->describe() << " at " << t;
      ++checked;
    }
  }
}

TEST(Curve, CirclePointsLieAtTheRadius) {
  const auto circle = make_circle(0.2);
  EXPECT_TRUE(circle->is_closed());
  EXPECT_DOUBLE_EQ(circle->theta_begin(), 0.0);
  EXPECT_DOUBLE_EQ(circle->theta_end(), 2 * kPi);
  for (int i = 0; i <= 100; ++i) {
    const double t = 2 * kPi * i / 100;
    EXPECT_NEAR(circle->point(t).norm(), 0.2, 1e-15);
    EXPECT_NEAR(circle->tangent(t).norm(), 0.2, 1e-15);
    EXPECT_NEAR(circle->point(t).dot(circle->tangent(t)), 0.0, 1e-15);
  }
  EXPECT_TRUE(circle->point(0.0).isApprox(Eigen::Vector2d(0.2, 0.0)));
  EXPECT_LT((circle->point(2 * kPi) - circle->point(0.0)).norm(), 1e-15);
}

TEST(Curve, EllipseSatisfiesItsEquation) {
  const auto ellipse = make_ellipse(0.3, 0.1);
  for (int i = 0; i <= 100; ++i) {
    const Eigen::Vector2d p = ellipse->point(2 * kPi * i / 100);
    EXPECT_NEAR(p.x() * p.x() / 0.09 + p.y() * p.y() / 0.01, 1.0, 1e-14);
  }
}

TEST(Curve, LemniscateSatisfiesBernoulliEquation) {
  const double a = 0.3;
  const auto lemniscate = make_lemniscate(a);
  EXPECT_TRUE(lemniscate->is_closed());
  for (int i = 0; i <= 200; ++i) {
    const Eigen::Vector2d p = lemniscate->point(2 * kPi * i / 200);
    const double r2 = p.squaredNorm();
    EXPECT_NEAR(r2 * r2, a * a * (p.x() * p.x() - p.y() * p.y()), 1e-15);
  }
  EXPECT_TRUE(lemniscate->point(0.0).isApprox(Eigen::Vector2d(a, 0.0)));
  EXPECT_LT(lemniscate->point(kPi / 2).norm(), 1e-16);  // the double point
  EXPECT_TRUE(lemniscate->point(kPi).isApprox(Eigen::Vector2d(-a, 0.0)));
}

TEST(Curve, LineIsCentredAndArcLengthParameterized) {
  const auto line = make_line(0.5);
  EXPECT_FALSE(line->is_closed());
  EXPECT_TRUE(line->point(line->theta_begin()).isApprox(Eigen::Vector2d(-0.25, 0.0)));
  EXPECT_TRUE(line->point(line->theta_end()).isApprox(Eigen::Vector2d(0.25, 0.0)));
  EXPECT_DOUBLE_EQ(line->tangent(0.1).norm(), 1.0);
}

TEST(Curve, RasterCoversTheRectangleWithTheGivenLines) {
  const double w = 0.4;
  const double h = 0.3;
  const int lines = 5;
  const auto raster = make_raster(w, h, lines);
  EXPECT_FALSE(raster->is_closed());
  EXPECT_NEAR(raster->theta_end(), lines * w + h, 1e-15);
  std::vector<double> min_x(lines, 1e9);
  std::vector<double> max_x(lines, -1e9);
  const int n = 20000;
  for (int i = 0; i <= n; ++i) {
    const double t = raster->theta_end() * i / n;
    const Eigen::Vector2d p = raster->point(t);
    EXPECT_LE(std::abs(p.x()), w / 2 + 1e-15);
    EXPECT_LE(std::abs(p.y()), h / 2 + 1e-15);
    EXPECT_NEAR(raster->tangent(t).norm(), 1.0, 1e-15);
    for (int line = 0; line < lines; ++line) {
      if (std::abs(p.y() - (-h / 2 + h * line / (lines - 1))) < 1e-12) {
        min_x[line] = std::min(min_x[line], p.x());
        max_x[line] = std::max(max_x[line], p.x());
      }
    }
  }
  for (int line = 0; line < lines; ++line) {  // each pass spans the width (to the grid step)
    EXPECT_LT(min_x[line], -w / 2 + 1e-3) << line;
    EXPECT_GT(max_x[line], w / 2 - 1e-3) << line;
  }
  // Boustrophedon: starts bottom-left, first pass along +x, second along −x, ends top-right.
  EXPECT_TRUE(raster->point(0.0).isApprox(Eigen::Vector2d(-w / 2, -h / 2)));
  EXPECT_TRUE(raster->tangent(0.1).isApprox(Eigen::Vector2d(1.0, 0.0)));
  EXPECT_TRUE(raster->tangent(w + h / 4 + 0.1).isApprox(Eigen::Vector2d(-1.0, 0.0)));
  EXPECT_TRUE(raster->point(raster->theta_end()).isApprox(Eigen::Vector2d(w / 2, h / 2)));
}

TEST(Curve, SingleLineRasterIsOnePassThroughTheCentre) {
  const auto raster = make_raster(0.4, 0.3, 1);
  EXPECT_NEAR(raster->theta_end(), 0.4, 1e-15);
  EXPECT_LT(raster->point(0.2).norm(), 1e-15);
  EXPECT_TRUE(raster->point(0.0).isApprox(Eigen::Vector2d(-0.2, 0.0)));
}

TEST(Curve, PolylineIsArcLengthParameterizedThroughItsVertices) {
  const std::vector<Eigen::Vector2d> pts = {{0.0, 0.0}, {0.3, 0.0}, {0.3, 0.4}};
  const auto poly = make_polyline(pts);
  EXPECT_FALSE(poly->is_closed());
  EXPECT_NEAR(poly->theta_end(), 0.7, 1e-15);
  EXPECT_TRUE(poly->point(0.3).isApprox(pts[1]));
  EXPECT_TRUE(poly->point(0.7).isApprox(pts[2]));
  EXPECT_TRUE(poly->point(0.5).isApprox(Eigen::Vector2d(0.3, 0.2)));
  EXPECT_TRUE(poly->tangent(0.3).isApprox(Eigen::Vector2d(0.0, 1.0)));  // right derivative
  EXPECT_TRUE(poly->tangent(0.7).isApprox(Eigen::Vector2d(0.0, 1.0)));
  const auto loop = make_polyline({{0, 0}, {1, 0}, {1, 1}, {0, 0}});
  EXPECT_TRUE(loop->is_closed());
}

TEST(Curve, DescribeNamesTheKind) {
  EXPECT_EQ(make_circle(0.2)->describe(), "circle(r=0.2 m)");
  EXPECT_NE(make_raster(0.4, 0.3, 5)->describe().find("lines=5"), std::string::npos);
  EXPECT_NE(make_lemniscate(0.3)->describe().find("lemniscate"), std::string::npos);
}

TEST(Curve, ParameterOutsideTheRangeThrows) {
  const auto circle = make_circle(0.2);
  expect_throws_with([&] { (void)circle->point(-0.1); }, "expected theta in");
  expect_throws_with([&] { (void)circle->tangent(7.0); }, "got 7");
  expect_throws_with([&] { (void)circle->point(std::nan("")); }, "got nan");
  EXPECT_NO_THROW((void)circle->point(2 * kPi + 1e-12));  // rounding slack, clamped
}

TEST(Curve, FactoriesRejectBadSizes) {
  const double inf = std::numeric_limits<double>::infinity();
  expect_throws_with([] { (void)make_circle(0.0); }, "expected radius to be a finite number > 0");
  expect_throws_with([] { (void)make_circle(-1.0); }, "got -1");
  expect_throws_with([] { (void)make_line(std::nan("")); }, "length");
  expect_throws_with([&] { (void)make_ellipse(0.3, inf); }, "semi-axis b");
  expect_throws_with([] { (void)make_lemniscate(0.0); }, "lemniscate");
  expect_throws_with([] { (void)make_raster(0.4, -0.3, 5); }, "height");
  expect_throws_with([] { (void)make_raster(0.4, 0.3, 0); }, "lines <= 1000000, got 0");
  expect_throws_with([] { (void)make_raster(0.4, 0.3, 2'000'000); }, "got 2000000");
}

TEST(Curve, PolylineRejectsBadPoints) {
  expect_throws_with([] { (void)make_polyline({}); }, "expected at least 2 points, got 0");
  expect_throws_with([] { (void)make_polyline({{0, 0}}); }, "got 1");
  expect_throws_with([] { (void)make_polyline({{0, 0}, {1, 0}, {1, 0}}); },
                     "point 2 equal to point 1");
  expect_throws_with([] { (void)make_polyline({{0, 0}, {std::nan(""), 0}}); },
                     "expected finite coordinates, got point 1");
}

TEST(Curve, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const auto circle = make_circle(1.0);
  vbic::testing::expect_all_rejected({
      {"line NaN", [] { (void)make_line(kNaN); }, "length"},
      {"line inf", [] { (void)make_line(kInf); }, "length"},
      {"line 1e300", [] { (void)make_line(kHuge); }, "length"},
      {"circle 0", [] { (void)make_circle(0.0); }, "radius"},
      {"circle -1", [] { (void)make_circle(-1.0); }, "radius"},
      {"circle 1e300 (its length overflows)", [] { (void)make_circle(kHuge); }, "radius"},
      {"ellipse b NaN", [] { (void)make_ellipse(1.0, kNaN); }, "semi-axis b"},
      {"ellipse a 1e300", [] { (void)make_ellipse(kHuge, 1.0); }, "semi-axis a"},
      {"lemniscate inf", [] { (void)make_lemniscate(kInf); }, "lemniscate"},
      {"raster width 1e300", [] { (void)make_raster(kHuge, 1.0, 3); }, "width"},
      {"raster height NaN", [] { (void)make_raster(1.0, kNaN, 3); }, "height"},
      {"raster 0 lines", [] { (void)make_raster(1.0, 1.0, 0); }, "lines"},
      {"raster 2^31-1 lines", [] { (void)make_raster(1.0, 1.0, 2147483647); }, "lines"},
      {"polyline empty", [] { (void)make_polyline({}); }, "at least 2"},
      {"polyline one point", [] { (void)make_polyline({{0, 0}}); }, "at least 2"},
      {"polyline NaN", [] { (void)make_polyline({{0, 0}, {kNaN, 1}}); }, "point 1"},
      {"polyline inf", [] { (void)make_polyline({{0, 0}, {1, 1}, {1, -kInf}}); }, "point 2"},
      {"polyline 1e300 (lengths overflow)", [] { (void)make_polyline({{0, 0}, {kHuge, 0}, {-kHuge, 0}}); }, "point 1"},
      {"polyline 1e200 (squares overflow)", [] { (void)make_polyline({{0, 0}, {1e200, 1e200}}); }, "point 1"},
      {"polyline repeated", [] { (void)make_polyline({{0, 0}, {0, 0}}); }, "point 1"},
      {"point(NaN)", [&] { (void)circle->point(kNaN); }, "theta"},
      {"tangent(inf)", [&] { (void)circle->tangent(kInf); }, "theta"},
      {"point(1e300)", [&] { (void)circle->point(kHuge); }, "theta"},
  });
  // The largest sizes allowed still have finite lengths and points.
  const auto big = make_circle(geometry::kMaxCoordinate_m);
  EXPECT_TRUE(big->point(1.0).allFinite());
  EXPECT_NO_THROW((void)make_polyline({{-geometry::kMaxCoordinate_m, 0}, {geometry::kMaxCoordinate_m, 0}}));
}

}  // namespace
}  // namespace vbic::planning
