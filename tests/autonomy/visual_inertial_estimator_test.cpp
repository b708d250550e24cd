#include "vbic/autonomy/visual_inertial_estimator.hpp"

#include "vbic/geometry/so3.hpp"

#include "vbic/sim/imu.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>

namespace vbic::autonomy {
namespace {

// A body at height 1.5 m on a circle of radius r about the z axis, at angular rate w, turning
// with it: its tangent is y_B.
sim::BodyState on_circle(double r, double w, double t) {
  sim::BodyState s;
  s.X_WB.linear() = geometry::exp_so3(Eigen::Vector3d(0, 0, w * t));
  s.X_WB.translation() = Eigen::Vector3d(r * std::cos(w * t), r * std::sin(w * t), 1.5);
  s.V_B << 0, 0, w, 0, r * w, 0;
  return s;
}

// A body on a circle at 0.5 m/s, turning with it, sensed by a biased IMU and by poses every
// 0.1 s that arrive 50 ms late: the estimate must stay within a few millimetres.
TEST(VisualInertialEstimator, TracksACircleFromABiasedImuAndLatePoses) {
  const double r = 1.0, w = 0.5, h = 1e-3, period = 0.1, latency = 0.05;
  const auto truth = [&](double t) { return on_circle(r, w, t); };
  sim::ImuParams ip;
  sim::Imu imu(ip);
  VisualInertialEstimator est(truth(0), 0.0);
  std::deque<std::pair<double, geometry::Posed>> pending;
  double worst = 0, worst_angle = 0;
  for (int k = 0; k < 20000; ++k) {
    const double t = k * h;
    est.propagate(imu.measure(t, truth(t), h), h);
    if (k % 100 == 0) pending.emplace_back(t, truth(t).X_WB);
    while (!pending.empty() && pending.front().first + latency <= t + 1e-9) {
      EXPECT_TRUE(est.correct(pending.front().first, pending.front().second, period));
      pending.pop_front();
    }
    if (t > 2.0) {
      const sim::BodyState e = est.estimate(), s = truth(est.time_s());
      worst = std::max(worst, (e.X_WB.translation() - s.X_WB.translation()).norm());
      worst_angle = std::max(worst_angle, geometry::log_so3(Eigen::Matrix3d(e.X_WB.linear().transpose() * s.X_WB.linear())).norm());
    }
  }
  EXPECT_LT(worst, 0.01);
  EXPECT_LT(worst_angle, 0.005);
  EXPECT_FALSE(est.correct(-5.0, truth(0).X_WB, period)) << "older than the history";
}

// Dead reckoning at rest for 3 s without any pose: a 0.05 m/s² bias alone would carry the
// estimate b t²/2 ≈ 0.2 m away; subtracting the known biases leaves the white noise's random
// walk (σ ≈ q t^{3/2} / √3 ≈ 6 mm per axis).
TEST(VisualInertialEstimator, SubtractsKnownBiases) {
  sim::ImuParams ip;
  ip.accel_bias_std = 0.05;
  ip.seed = 3;
  sim::BodyState rest;
  rest.X_WB.translation() = Eigen::Vector3d(0, 0, 1);
  const auto drift = [&](bool subtract) {
    sim::Imu imu(ip);
    VisualInertialEstimator est(rest, 0.0);
    if (subtract) est.set_imu_biases(imu.gyro_bias(), imu.accel_bias());
    const double h = 1e-3;
    for (int k = 0; k < 3000; ++k) est.propagate(imu.measure(k * h, rest, h), h);
    return (est.estimate().X_WB.translation() - rest.X_WB.translation()).norm();
  };
  EXPECT_GT(drift(false), 0.1);
  EXPECT_LT(drift(true), 0.03);
  VisualInertialEstimator e(rest, 0.0);
  EXPECT_THROW(e.set_imu_biases(Eigen::Vector3d::Constant(NAN), Eigen::Vector3d::Zero()), std::invalid_argument);
}

// An accelerometer bias nobody measured (0.05 m/s² σ per axis), on the circle of the first test
// for 40 s. Without the online estimate the filter settles b / ω² off in position and, what a
// controller damping on the estimate feels, 2ζω times that in velocity; with it both vanish and
// the estimate converges to the bias.
TEST(VisualInertialEstimator, EstimatesAnUnknownAccelerometerBias) {
  const double r = 1.0, w = 0.5, h = 1e-3, period = 0.1, latency = 0.05;
  const auto truth = [&](double t) { return on_circle(r, w, t); };
  sim::ImuParams ip;
  ip.accel_bias_std = 0.05;
  ip.accel_noise_density = 0.0;  // the steady errors below are the bias's, not the noise's
  ip.gyro_noise_density = 0.0;
  ip.gyro_bias_std = 0.0;
  ip.seed = 5;
  struct Errors {
    double position_m = 0, velocity_mps = 0;
    Eigen::Vector3d bias_B = Eigen::Vector3d::Zero();
  };
  const auto run = [&](double bias_frequency, bool biased = true) {
    VisualInertialParams params;
    params.bias_frequency_radps = bias_frequency;
    sim::ImuParams imu_params = ip;
    if (!biased) imu_params.accel_bias_std = 0.0;
    sim::Imu imu(imu_params);
    VisualInertialEstimator est(truth(0), 0.0, params);
    std::deque<std::pair<double, geometry::Posed>> pending;
    Errors mean;
    int n = 0;
    for (int k = 0; k < 40000; ++k) {
      const double t = k * h;
      est.propagate(imu.measure(t, truth(t), h), h);
      if (k % 100 == 0) pending.emplace_back(t, truth(t).X_WB);
      while (!pending.empty() && pending.front().first + latency <= t + 1e-9) {
        est.correct(pending.front().first, pending.front().second, period);
        pending.pop_front();
      }
      if (t > 30.0) {
        const sim::BodyState e = est.estimate(), s = truth(est.time_s());
        mean.position_m += (e.X_WB.translation() - s.X_WB.translation()).norm();
        mean.velocity_mps += (e.X_WB.linear() * e.V_B.tail<3>() - s.X_WB.linear() * s.V_B.tail<3>()).norm();
        ++n;
      }
    }
    mean.position_m /= n;
    mean.velocity_mps /= n;
    mean.bias_B = est.residual_accel_bias_B() - imu.accel_bias();
    return mean;
  };
  sim::Imu probe(ip);
  const double b = probe.accel_bias().norm();
  VisualInertialParams defaults;
  const double omega = defaults.position_frequency_radps, two_zeta_omega = 2 * defaults.position_damping * omega;
  ASSERT_GT(b, 0.03);
  const Errors off = run(0.0), on = run(defaults.bias_frequency_radps);
  // The floor: the same flight without any bias (the strapdown integration's own lag on the circle).
  const Errors floor = run(0.0, false);
  std::printf("[ info     ] unknown accelerometer bias %.3f m/s2: position / velocity error %.2f mm / %.1f mm/s without "
              "the bias estimate, %.3f mm / %.3f mm/s with it (bias error %.4f m/s2); %.3f mm / %.3f mm/s unbiased\n",
              b, 1e3 * off.position_m, 1e3 * off.velocity_mps, 1e3 * on.position_m, 1e3 * on.velocity_mps, on.bias_B.norm(),
              1e3 * floor.position_m, 1e3 * floor.velocity_mps);
  // Without: the continuous-time law's steady errors, within the discretisation's 25 %.
  EXPECT_NEAR(off.position_m, b / (omega * omega), 0.25 * b / (omega * omega));
  EXPECT_NEAR(off.velocity_mps, two_zeta_omega * b / (omega * omega), 0.25 * two_zeta_omega * b / (omega * omega));
  // With: what an unbiased IMU gives, to within a hundredth of the errors without it, and the
  // bias itself to 2 %.
  EXPECT_LT(on.position_m, floor.position_m + 0.01 * off.position_m);
  EXPECT_LT(on.velocity_mps, floor.velocity_mps + 0.01 * off.velocity_mps);
  EXPECT_LT(on.bias_B.norm(), 0.02 * b);
}

TEST(VisualInertialEstimator, RejectsBadInput) {
  VisualInertialParams p;
  p.attitude_gain = 2.0;
  EXPECT_THROW(VisualInertialEstimator(sim::BodyState{}, 0.0, p), std::invalid_argument);
  p = VisualInertialParams{};
  p.bias_frequency_radps = -1.0;
  EXPECT_THROW(VisualInertialEstimator(sim::BodyState{}, 0.0, p), std::invalid_argument);
  VisualInertialEstimator e(sim::BodyState{}, 0.0);
  EXPECT_THROW(e.propagate(sim::ImuSample{}, 0.0), std::invalid_argument);
}

TEST(VisualInertialEstimator, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const sim::BodyState start = on_circle(1.0, 0.5, 0.0);
  const auto params_with = [&](auto change) {
    return [=] {
      VisualInertialParams p;
      change(p);
      VisualInertialEstimator e(start, 0.0, p);
    };
  };
  VisualInertialEstimator estimator(start, 0.0);
  const sim::BodyState before = estimator.estimate();
  sim::BodyState nan_state = start, sheared = start;
  nan_state.V_B[1] = kNaN;
  sheared.X_WB.linear()(0, 1) += 0.2;
  sim::ImuSample nan_sample, huge_sample;
  nan_sample.gyro_B.x() = kNaN;
  huge_sample.accel_B.x() = std::numeric_limits<double>::max();
  geometry::Posed nan_pose = start.X_WB;
  nan_pose.translation().y() = kNaN;
  vbic::testing::expect_all_rejected({
      {"frequency 0", params_with([](auto& p) { p.position_frequency_radps = 0; }), "position_frequency_radps"},
      {"damping NaN", params_with([&](auto& p) { p.position_damping = kNaN; }), "position_damping"},
      {"attitude gain 2", params_with([](auto& p) { p.attitude_gain = 2; }), "attitude_gain"},
      {"bias frequency -1", params_with([](auto& p) { p.bias_frequency_radps = -1; }), "bias_frequency_radps"},
      {"gravity inf", params_with([&](auto& p) { p.gravity_mps2 = kInf; }), "gravity_mps2"},
      {"history 0", params_with([](auto& p) { p.history_s = 0; }), "history_s"},
      {"initial NaN", [&] { VisualInertialEstimator e(nan_state, 0.0); }, "initial state"},
      {"initial sheared", [&] { VisualInertialEstimator e(sheared, 0.0); }, "initial state"},
      {"initial time inf", [&] { VisualInertialEstimator e(start, kInf); }, "initial state"},
      {"biases NaN", [&] { estimator.set_imu_biases(Eigen::Vector3d::Constant(kNaN), Eigen::Vector3d::Zero()); }, "biases"},
      {"propagate NaN", [&] { estimator.propagate(nan_sample, 0.001); }, "finite sample"},
      {"propagate dt 0", [&] { estimator.propagate(sim::ImuSample{}, 0.0); }, "dt"},
      {"propagate dt inf", [&] { estimator.propagate(sim::ImuSample{}, kInf); }, "dt"},
      {"propagate DBL_MAX m/s² for 10 s (overflows)", [&] { estimator.propagate(huge_sample, 10.0); }, "overflows"},
      {"correct NaN pose", [&] { (void)estimator.correct(0.0, nan_pose, 0.1); }, "finite rigid pose"},
      {"correct sheared pose", [&] { (void)estimator.correct(0.0, sheared.X_WB, 0.1); }, "finite rigid pose"},
      {"correct at NaN", [&] { (void)estimator.correct(kNaN, start.X_WB, 0.1); }, "finite time"},
      {"correct period 0", [&] { (void)estimator.correct(0.0, start.X_WB, 0.0); }, "period"},
      {"correct period DBL_MAX (overflows)", [&] {
         geometry::Posed moved = start.X_WB;
         moved.translation().x() += 1.0;
         (void)estimator.correct(0.0, moved, std::numeric_limits<double>::max());
       }, "overflows"},
  });
  // Every rejected call left the estimate as it was.
  EXPECT_TRUE(estimator.estimate().X_WB.isApprox(before.X_WB));
  EXPECT_EQ(estimator.time_s(), 0.0);
}

}  // namespace
}  // namespace vbic::autonomy
