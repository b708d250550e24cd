#include "vbic/planning/curve_sampling.hpp"
#include "vbic/geometry/point_cloud.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace vbic::planning {
namespace {

constexpr double kPi = std::numbers::pi;

/// Independent ground truth: composite Simpson on the speed, 400 panels.
double simpson_length(const Curve& c, double t0, double t1) {
  const int n = 400;
  const double h = (t1 - t0) / n;
  double sum = c.tangent(t0).norm() + c.tangent(t1).norm();
  for (int i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * c.tangent(t0 + i * h).norm();
  return sum * h / 3.0;
}

/// Gauss–Kummer series for the perimeter of an ellipse.
double ellipse_perimeter(double a, double b) {
  const double h = std::pow((a - b) / (a + b), 2);
  double coeff = 1.0;
  double sum = 1.0;
  for (int n = 1; n < 80; ++n) {
    coeff *= (0.5 - n + 1) / n;
    sum += coeff * coeff * std::pow(h, n);
  }
  return kPi * (a + b) * sum;
}

TEST(SampleByCount, OpenCurveIncludesBothEnds) {
  const auto line = make_line(0.5);
  const auto samples = sample_by_count(*line, 6);
  ASSERT_EQ(samples.size(), 6u);
  EXPECT_DOUBLE_EQ(samples.front().theta, line->theta_begin());
  EXPECT_DOUBLE_EQ(samples.back().theta, line->theta_end());
  for (std::size_t k = 1; k < samples.size(); ++k) {
    EXPECT_NEAR(samples[k].xy.x() - samples[k - 1].xy.x(), 0.1, 1e-15);
  }
}

TEST(SampleByCount, ClosedCurveDoesNotRepeatTheEnd) {
  const auto circle = make_circle(0.2);
  const auto samples = sample_by_count(*circle, 8);
  ASSERT_EQ(samples.size(), 8u);
  EXPECT_DOUBLE_EQ(samples.front().theta, 0.0);
  EXPECT_NEAR(samples.back().theta, 2 * kPi * 7 / 8, 1e-15);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    EXPECT_TRUE(samples[k].xy.isApprox(circle->point(samples[k].theta)));
  }
}

TEST(SampleByCount, RejectsBadCounts) {
  const auto circle = make_circle(0.2);
  EXPECT_THROW((void)sample_by_count(*circle, 1), std::invalid_argument);
  EXPECT_THROW((void)sample_by_count(*circle, -3), std::invalid_argument);
  EXPECT_THROW((void)sample_by_count(*circle, 10'000'001), std::invalid_argument);
  try {
    (void)sample_by_count(*circle, 0);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("got 0"), std::string::npos) << e.what();
  }
}

TEST(CurveLength, MatchesClosedForms) {
  EXPECT_NEAR(curve_length(*make_circle(0.2)), 2 * kPi * 0.2, 1e-14);
  EXPECT_NEAR(curve_length(*make_line(0.5)), 0.5, 1e-15);
  EXPECT_NEAR(curve_length(*make_ellipse(0.3, 0.1)), ellipse_perimeter(0.3, 0.1), 1e-13);
  // Lemniscate of Bernoulli: length 2ϖa, ϖ the lemniscate constant.
  EXPECT_NEAR(curve_length(*make_lemniscate(0.3)), 2 * 2.622057554292119810 * 0.3, 1e-13);
  EXPECT_NEAR(curve_length(*make_raster(0.4, 0.3, 5)), 5 * 0.4 + 0.3, 1e-14);
}

TEST(SampleBySpacing, SamplesAreEvenInArcLength) {
  for (const auto& curve : {make_ellipse(0.3, 0.1), make_lemniscate(0.3), make_circle(0.2)}) {
    const double length = curve_length(*curve);
    const auto samples = sample_by_spacing(*curve, 0.01);
    const auto n = static_cast<double>(samples.size());  // closed: n intervals
    const double step = length / n;
    EXPECT_LE(step, 0.01);
    EXPECT_GT(step, 0.01 * (n - 1) / n);
    EXPECT_EQ(samples.front().theta, curve->theta_begin());
    for (std::size_t k = 1; k < samples.size(); ++k) {
      EXPECT_NEAR(simpson_length(*curve, samples[k - 1].theta, samples[k].theta), step, 1e-12)
          << curve->describe() << " sample " << k;
    }
    EXPECT_NEAR(simpson_length(*curve, samples.back().theta, curve->theta_end()), step, 1e-12);
  }
}

TEST(SampleBySpacing, OpenCurvesKeepBothEndpoints) {
  const auto raster = make_raster(0.4, 0.3, 5);  // length 2.3
  const auto samples = sample_by_spacing(*raster, 0.1);
  ASSERT_EQ(samples.size(), 24u);
  EXPECT_EQ(samples.front().theta, 0.0);
  EXPECT_EQ(samples.back().theta, raster->theta_end());
  EXPECT_TRUE(samples.back().xy.isApprox(Eigen::Vector2d(0.2, 0.15)));
  for (std::size_t k = 1; k < samples.size(); ++k) {
    EXPECT_NEAR(samples[k].theta - samples[k - 1].theta, 0.1, 1e-13);
  }
  // A spacing longer than the curve still gives its two ends.
  const auto line = make_line(0.5);
  const auto two = sample_by_spacing(*line, 3.0);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_TRUE(two[1].xy.isApprox(Eigen::Vector2d(0.25, 0.0)));
}

TEST(SampleBySpacing, ClosedCurveGetsAtLeastTwoSamples) {
  const auto samples = sample_by_spacing(*make_circle(0.2), 10.0);
  ASSERT_EQ(samples.size(), 2u);
  EXPECT_NEAR(samples[1].theta, kPi, 1e-12);
}

TEST(SampleBySpacing, RejectsBadSpacing) {
  const auto circle = make_circle(0.2);
  EXPECT_THROW((void)sample_by_spacing(*circle, 0.0), std::invalid_argument);
  EXPECT_THROW((void)sample_by_spacing(*circle, -0.01), std::invalid_argument);
  EXPECT_THROW((void)sample_by_spacing(*circle, std::nan("")), std::invalid_argument);
  EXPECT_THROW((void)sample_by_spacing(*circle, INFINITY), std::invalid_argument);
  try {
    (void)sample_by_spacing(*circle, 1e-9);  // 1.26e9 samples: over the cap
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cap"), std::string::npos) << e.what();
  }
}

TEST(CurveSampling, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const auto line = make_line(1.0);
  const auto long_line = make_line(geometry::kMaxCoordinate_m);
  vbic::testing::expect_all_rejected({
      {"count 0", [&] { (void)sample_by_count(*line, 0); }, "count"},
      {"count 1", [&] { (void)sample_by_count(*line, 1); }, "count"},
      {"count -1", [&] { (void)sample_by_count(*line, -1); }, "count"},
      {"count 2^31-1", [&] { (void)sample_by_count(*line, 2147483647); }, "count"},
      {"spacing NaN", [&] { (void)sample_by_spacing(*line, kNaN); }, "spacing"},
      {"spacing inf", [&] { (void)sample_by_spacing(*line, kInf); }, "spacing"},
      {"spacing 0", [&] { (void)sample_by_spacing(*line, 0.0); }, "spacing"},
      {"spacing -1", [&] { (void)sample_by_spacing(*line, -1.0); }, "spacing"},
      {"spacing 1e-300", [&] { (void)sample_by_spacing(*line, 1e-300); }, "cap"},
      {"spacing 1e-3 on 1e6 m", [&] { (void)sample_by_spacing(*long_line, 1e-3); }, "cap"},
  });
  EXPECT_EQ(sample_by_spacing(*line, kHuge).size(), 2u);  // a spacing longer than the curve: its two ends
  EXPECT_TRUE(std::isfinite(curve_length(*make_circle(geometry::kMaxCoordinate_m))));
}

}  // namespace
}  // namespace vbic::planning
