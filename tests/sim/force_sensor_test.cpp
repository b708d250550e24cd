// The tool's force/torque sensor model: ideal by default (the true wrench, bit for bit); its
// filter is the first-order low-pass it claims; its noise and bias have the σ they are given.
#include "vbic/sim/force_sensor.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cmath>
#include <numbers>

namespace vbic::sim {
namespace {

using geometry::Wrenchd;

TEST(ForceSensor, TheDefaultIsIdeal) {
  ForceSensor sensor;
  const Wrenchd W = (Wrenchd() << 0.1, -0.2, 0.3, -4.9, 0.7, 1e-17).finished();
  for (int k = 0; k < 3; ++k) EXPECT_TRUE((sensor.measure(W, 1e-3).array() == W.array()).all());
}

TEST(ForceSensor, TheFilterIsAFirstOrderLowPass) {
  // A step from 0 to 5 N: after one time constant 1/(2π f_c) the reading has 1 − e⁻¹ of it.
  ForceSensorParams p;
  p.bandwidth_hz = 20.0;
  ForceSensor sensor(p);
  const double h = 1e-3, tau = 1.0 / (2 * std::numbers::pi * p.bandwidth_hz);
  sensor.measure(Wrenchd::Zero(), h);
  Wrenchd step = Wrenchd::Zero();
  step[3] = 5.0;
  Wrenchd y;
  const int n = static_cast<int>(std::lround(tau / h));
  for (int k = 0; k < n; ++k) y = sensor.measure(step, h);
  EXPECT_NEAR(y[3], 5.0 * (1 - std::exp(-n * h / tau)), 1e-12);
  EXPECT_NEAR(y[3], 5.0 * (1 - std::exp(-1.0)), 0.05);
}

TEST(ForceSensor, NoiseAndBiasHaveTheirSigma) {
  // Bias: drawn once (the mean of many readings at rest); noise: the readings' spread about it.
  ForceSensorParams p;
  p.noise_std_N = 0.05;
  p.bias_std_N = 0.2;
  p.seed = 3;
  ForceSensor sensor(p);
  const int n = 20000;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum_sq = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d f = sensor.measure(Wrenchd::Zero(), 1e-3).tail<3>();
    sum += f;
    sum_sq += f.cwiseProduct(f);
  }
  const Eigen::Vector3d mean = sum / n;
  const Eigen::Vector3d sd = (sum_sq / n - mean.cwiseProduct(mean)).cwiseSqrt();
  EXPECT_LT((mean - sensor.bias_N()).cwiseAbs().maxCoeff(), 5 * p.noise_std_N / std::sqrt(n));
  EXPECT_LT((sd.array() / p.noise_std_N - 1).abs().maxCoeff(), 5 / std::sqrt(2.0 * n));  // 5 σ of a sample σ
  EXPECT_GT(sensor.bias_N().norm(), 0.0);
  ForceSensor again(p);  // seeded: the same run twice
  EXPECT_EQ(again.bias_N(), sensor.bias_N());
}

TEST(ForceSensor, RejectsBadParams) {
  using testing::kNaN;
  const auto with = [](auto change) {
    ForceSensorParams p;
    change(p);
    return p;
  };
  testing::expect_all_rejected({
      {"noise < 0", [&] { ForceSensor(with([](auto& p) { p.noise_std_N = -1; })); }, "noise_std_N"},
      {"bias NaN", [&] { ForceSensor(with([](auto& p) { p.bias_std_N = kNaN; })); }, "bias_std_N"},
      {"bandwidth < 0", [&] { ForceSensor(with([](auto& p) { p.bandwidth_hz = -1; })); }, "bandwidth_hz"},
      {"dt 0", [&] { ForceSensor().measure(Wrenchd::Zero(), 0.0); }, "dt_s"},
      {"wrench NaN", [&] { ForceSensor().measure(Wrenchd::Constant(kNaN), 1e-3); }, "finite"},
  });
}

}  // namespace
}  // namespace vbic::sim
