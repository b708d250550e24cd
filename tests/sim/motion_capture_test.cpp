#include "vbic/sim/motion_capture.hpp"

#include "vbic/geometry/so3.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace vbic::sim
