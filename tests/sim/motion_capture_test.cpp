#include "vbic/sim/motion_capture.hpp"

#include "vbic/geometry/so3.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cmath>

namespace vbic::sim {
namespace {

BodyState state_at(double t) {
  BodyState s;
  s.X_WB.translation() = Eigen::Vector3d(t, 2 * t, 0.5);
  s.X_WB.linear() = geometry::exp_so3(Eigen::Vector3d(0, 0, 0.1 * t));
  s.V_B << 0, 0, 0.1, 1, 2, 0;
  return s;
}

TEST(MotionCapture, DeliversSamplesAfterTheLatencyAtItsRate) {
  MotionCaptureParams p;
  p.rate_hz = 100;
  p.latency_s = 0.02;
  p.position_noise_m = p.attitude_noise_rad = p.linear_velocity_noise_mps = p.angular_velocity_noise_radps = 0;
  MotionCapture mocap(p);
  const double h = 1e-3;
  for (int k = 0; k <= 1000; ++k) {
    const double t = k * h;
    mocap.observe(t, state_at(t));
    const auto stamp = mocap.latest_stamp(t);
    if (t < p.latency_s - 1e-9) {
      EXPECT_FALSE(stamp.has_value()) << t;
      continue;
    }
    ASSERT_TRUE(stamp.has_value()) << t;
    // The newest sample is the last 10 ms tick at or before t − latency.
    const double expected = std::floor((t - p.latency_s) / 0.01 + 1e-9) * 0.01;
    EXPECT_NEAR(*stamp, expected, 1e-9) << t;
    EXPECT_NEAR(mocap.latest(t)->X_WB.translation().x(), expected, 1e-9);
  }
}

TEST(MotionCapture, NoiseHasTheStatedSpreadAndRepeatsForASeed) {
  MotionCaptureParams p;
  p.latency_s = 0;
  p.position_noise_m = 1e-3;
  p.attitude_noise_rad = 2e-3;
  auto run = [&] {
    MotionCapture mocap(p);
    std::vector<BodyState> out;
    const BodyState truth = state_at(0.3);
    for (int k = 0; k < 20000; ++k) {
      const double t = k / p.rate_hz;
      mocap.observe(t, truth);
      out.push_back(*mocap.latest(t));
    }
    return out;
  };
  const auto a = run();
  const auto b = run();
  const BodyState truth = state_at(0.3);
  double sum_p = 0, sum_r = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].X_WB.matrix(), b[i].X_WB.matrix());
    sum_p += (a[i].X_WB.translation() - truth.X_WB.translation()).squaredNorm();
    sum_r += geometry::log_so3(Eigen::Matrix3d(truth.X_WB.linear().transpose() * a[i].X_WB.linear())).squaredNorm();
  }
  const double n = static_cast<double>(a.size());
  EXPECT_NEAR(std::sqrt(sum_p / (3 * n)), p.position_noise_m, 0.03 * p.position_noise_m);
  EXPECT_NEAR(std::sqrt(sum_r / (3 * n)), p.attitude_noise_rad, 0.03 * p.attitude_noise_rad);
}

TEST(MotionCapture, RejectsBadParameters) {
  MotionCaptureParams p;
  p.rate_hz = 0;
  EXPECT_THROW(MotionCapture{p}, std::invalid_argument);
  p = {};
  p.latency_s = -1;
  EXPECT_THROW(MotionCapture{p}, std::invalid_argument);
}

TEST(MotionCapture, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const auto params_with = [](auto change) {
    return [=] {
      MotionCaptureParams p;
      change(p);
      MotionCapture m(p);
    };
  };
  MotionCapture mocap;
  BodyState nan_state = state_at(0.0);
  nan_state.X_WB.translation().x() = kNaN;
  vbic::testing::expect_all_rejected({
      {"rate 0", params_with([](auto& p) { p.rate_hz = 0; }), "rate_hz"},
      {"rate NaN", params_with([&](auto& p) { p.rate_hz = kNaN; }), "rate_hz"},
      {"rate inf", params_with([&](auto& p) { p.rate_hz = kInf; }), "rate_hz"},
      {"latency -1", params_with([](auto& p) { p.latency_s = -1; }), "latency_s"},
      {"position noise NaN", params_with([&](auto& p) { p.position_noise_m = kNaN; }), "position_noise_m"},
      {"attitude noise inf", params_with([&](auto& p) { p.attitude_noise_rad = kInf; }), "attitude_noise_rad"},
      {"velocity noise -1", params_with([](auto& p) { p.linear_velocity_noise_mps = -1; }), "linear_velocity_noise_mps"},
      {"rate noise NaN", params_with([&](auto& p) { p.angular_velocity_noise_radps = kNaN; }), "angular_velocity_noise_radps"},
      {"observe at NaN", [&] { mocap.observe(kNaN, state_at(0.0)); }, "time"},
      {"observe at inf", [&] { mocap.observe(kInf, state_at(0.0)); }, "time"},
      {"observe a NaN state", [&] { mocap.observe(0.0, nan_state); }, "truth"},
      {"latest at NaN", [&] { (void)mocap.latest(kNaN); }, "t_s"},
      {"latest_stamp at inf", [&] { (void)mocap.latest_stamp(kInf); }, "t_s"},
  });
  // A rate so high that every physics step is a capture tick takes one sample per call, no more.
  MotionCaptureParams fast;
  fast.rate_hz = 1e300;
  fast.latency_s = 0;
  MotionCapture m(fast);
  for (int k = 0; k < 10; ++k) m.observe(1e-3 * k, state_at(1e-3 * k));
  ASSERT_TRUE(m.latest_stamp(1.0).has_value());
  EXPECT_DOUBLE_EQ(*m.latest_stamp(1.0), 9e-3);
}

}  // namespace
}  // namespace vbic::sim
