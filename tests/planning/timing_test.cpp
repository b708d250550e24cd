#include "vbic/planning/timing.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cmath>
#include <stdexcept>

namespace vbic::planning {
namespace {

/// Samples t over [−0.1, T + 0.1] and checks limits, monotonicity and ṡ, s̈ vs differences.
void expect_respects_limits(const PathTiming& timing, const TimingParams& params) {
  const double T = timing.duration();
  const int n = 4000;
  const double dt = (T + 0.2) / n;
  double previous_s = timing.arc_length_at(-0.1);
  for (int i = 1; i <= n; ++i) {
    const double t = -0.1 + i * dt;
    const double s = timing.arc_length_at(t);
    EXPECT_GE(s, previous_s);
    EXPECT_LE(timing.speed_at(t), params.speed_mps * (1 + 1e-12));
    EXPECT_LE(std::abs(timing.accel_at(t)), params.max_accel_mps2);
    // Mean speed over the step is bounded too, and matches ṡ to O(a dt).
    EXPECT_LE((s - previous_s) / dt, params.speed_mps * (1 + 1e-9));
    const double mid = t - 0.5 * dt;
    EXPECT_NEAR((s - previous_s) / dt, timing.speed_at(mid), params.max_accel_mps2 * dt);
    previous_s = s;
  }
  const double h = 1e-6;
  for (int i = 1; i < 50; ++i) {  // s̈ vs central differences of ṡ, away from phase switches
    const double t = T * i / 50.0;
    if (timing.accel_at(t - h) != timing.accel_at(t + h)) continue;
    EXPECT_NEAR((timing.speed_at(t + h) - timing.speed_at(t - h)) / (2 * h), timing.accel_at(t),
                1e-6);
  }
  EXPECT_EQ(timing.arc_length_at(T), timing.arc_length_table().back());
  EXPECT_EQ(timing.arc_length_at(T + 5.0), timing.arc_length_table().back());
  EXPECT_EQ(timing.arc_length_at(0.0), timing.arc_length_table().front());
  EXPECT_EQ(timing.speed_at(0.0), 0.0);
  EXPECT_EQ(timing.speed_at(T), 0.0);
}

TEST(PathTiming, TrapezoidReachesCruiseSpeedAndTheEnd) {
  const TimingParams params{0.05, 0.1};
  const PathTiming timing({0.0, 0.4, 1.0}, params);
  // L/v + v/a: two ramps of v/a each cover v²/a, the rest at v.
  EXPECT_NEAR(timing.duration(), 1.0 / 0.05 + 0.05 / 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(timing.peak_speed(), 0.05);
  EXPECT_NEAR(timing.speed_at(10.0), 0.05, 1e-15);
  EXPECT_NEAR(timing.arc_length_at(0.5), 0.5 * 0.1 * 0.25, 1e-15);
  expect_respects_limits(timing, params);
}

TEST(PathTiming, ShortPathIsTriangular) {
  const TimingParams params{0.05, 0.1};
  const PathTiming timing({0.0, 0.01}, params);  // v²/a = 0.025 > L
  EXPECT_NEAR(timing.peak_speed(), std::sqrt(0.1 * 0.01), 1e-15);
  EXPECT_NEAR(timing.duration(), 2 * std::sqrt(0.01 / 0.1), 1e-12);
  EXPECT_NEAR(timing.speed_at(0.5 * timing.duration()), timing.peak_speed(), 1e-12);
  expect_respects_limits(timing, params);
}

TEST(PathTiming, OffsetTableAndZeroLength) {
  const PathTiming offset({2.0, 2.5, 3.0}, {});
  EXPECT_NEAR(offset.length(), 1.0, 1e-15);
  EXPECT_EQ(offset.arc_length_at(-1.0), 2.0);
  EXPECT_NEAR(offset.fractional_index_of_arc_length(2.75), 1.5, 1e-15);
  const PathTiming still({1.0, 1.0}, {});
  EXPECT_EQ(still.duration(), 0.0);
  EXPECT_EQ(still.speed_at(0.0), 0.0);
  EXPECT_EQ(still.fractional_index_at(0.0), 1.0);
}

TEST(PathTiming, FractionalIndexInvertsTheTable) {
  const PathTiming timing({0.0, 1.0, 1.0, 3.0}, {});
  EXPECT_EQ(timing.fractional_index_of_arc_length(-1.0), 0.0);
  EXPECT_NEAR(timing.fractional_index_of_arc_length(0.5), 0.5, 1e-15);
  EXPECT_EQ(timing.fractional_index_of_arc_length(1.0), 2.0);  // skips the zero-length segment
  EXPECT_NEAR(timing.fractional_index_of_arc_length(2.0), 2.5, 1e-15);
  EXPECT_EQ(timing.fractional_index_of_arc_length(3.0), 3.0);
  EXPECT_EQ(timing.fractional_index_of_arc_length(9.0), 3.0);
  EXPECT_EQ(timing.fractional_index_at(timing.duration()), 3.0);
  EXPECT_EQ(timing.fractional_index_at(0.0), 0.0);
  for (int i = 0; i <= 100; ++i) {  // s_k + u Δs reproduces s(t)
    const double t = timing.duration() * i / 100;
    const double index = timing.fractional_index_at(t);
    const auto k = static_cast<std::size_t>(std::min(index, 2.0));
    const auto& s = timing.arc_length_table();
    EXPECT_NEAR(s[k] + (index - k) * (s[k + 1] - s[k]), timing.arc_length_at(t), 1e-14);
  }
}

TEST(PathTiming, RejectsBadInputs) {
  EXPECT_THROW(PathTiming({0.0}, {}), std::invalid_argument);
  EXPECT_THROW(PathTiming({0.0, 1.0, 0.5}, {}), std::invalid_argument);
  EXPECT_THROW(PathTiming({0.0, std::nan("")}, {}), std::invalid_argument);
  EXPECT_THROW(PathTiming({0.0, 1.0}, {0.0, 0.1}), std::invalid_argument);
  EXPECT_THROW(PathTiming({0.0, 1.0}, {0.05, -0.1}), std::invalid_argument);
  EXPECT_THROW(PathTiming({0.0, 1.0}, {INFINITY, 0.1}), std::invalid_argument);
  try {
    PathTiming({0.0, 1.0, 0.5}, {});
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("s[2] = 0.5 after 1"), std::string::npos) << e.what();
  }
  const PathTiming timing({0.0, 1.0}, {});
  EXPECT_THROW((void)timing.arc_length_at(std::nan("")), std::invalid_argument);
  EXPECT_THROW((void)timing.fractional_index_of_arc_length(INFINITY), std::invalid_argument);
}

TEST(CumulativeChordLength, SumsSegmentLengths) {
  const auto s = cumulative_chord_length({{0, 0, 0}, {3, 4, 0}, {3, 4, 0}, {3, 4, 2}});
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[0], 0.0);
  EXPECT_NEAR(s[1], 5.0, 1e-15);
  EXPECT_NEAR(s[2], 5.0, 1e-15);
  EXPECT_NEAR(s[3], 7.0, 1e-15);
  EXPECT_THROW((void)cumulative_chord_length({{0, 0, 0}, {std::nan(""), 0, 0}}),
               std::invalid_argument);
}

TEST(PathTiming, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const auto timing = [](std::vector<double> s, TimingParams p = {}) { return [=] { PathTiming t(s, p); }; };
  const PathTiming good({0.0, 1.0, 2.0}, {});
  vbic::testing::expect_all_rejected({
      {"params speed NaN", [] { validate(TimingParams{kNaN, 0.1}); }, "speed_mps"},
      {"params speed 0", [] { validate(TimingParams{0.0, 0.1}); }, "speed_mps"},
      {"params accel inf", [] { validate(TimingParams{0.05, kInf}); }, "max_accel_mps2"},
      {"params accel -1", [] { validate(TimingParams{0.05, -1.0}); }, "max_accel_mps2"},
      {"chord NaN", [] { (void)cumulative_chord_length({{0, 0, 0}, {kNaN, 0, 0}}); }, "point 1"},
      {"chord inf", [] { (void)cumulative_chord_length({{0, 0, kInf}}); }, "point 0"},
      {"chord 1e300 (the lengths overflow)", [] { (void)cumulative_chord_length({{0, 0, 0}, {kHuge, 0, 0}}); }, "point 1"},
      {"empty table", timing({}), "at least 2"},
      {"one sample", timing({0.0}), "at least 2"},
      {"NaN sample", timing({0.0, kNaN}), "s[1]"},
      {"decreasing", timing({0.0, 2.0, 1.0}), "s[2]"},
      {"span overflows", timing({-1.7e308, 1.7e308}), "length"},
      {"duration overflows", timing({0.0, 1e300}, {1e-300, 1e-300}), "duration"},
      {"arc_length_at NaN", [&] { (void)good.arc_length_at(kNaN); }, "finite"},
      {"speed_at inf", [&] { (void)good.speed_at(kInf); }, "finite"},
      {"accel_at NaN", [&] { (void)good.accel_at(kNaN); }, "finite"},
      {"fractional index NaN", [&] { (void)good.fractional_index_of_arc_length(kNaN); }, "finite"},
  });
  EXPECT_TRUE(cumulative_chord_length({}).empty());
  EXPECT_EQ(good.arc_length_at(kHuge), 2.0);
  EXPECT_EQ(good.fractional_index_of_arc_length(-kHuge), 0.0);
}

}  // namespace
}  // namespace vbic::planning
