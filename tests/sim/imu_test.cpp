#include "vbic/sim/imu.hpp"

#include "vbic/geometry/so3.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cmath>

namespace vbic::sim {
namespace {

TEST(Imu, ReadsGravityAndRotationWithTheStatedNoiseAndBias) {
  ImuParams p;
  Imu imu(p);
  BodyState s;
  s.X_WB.linear() = geometry::exp_so3(Eigen::Vector3d(0.2, -0.1, 0.5));
  s.V_B << 0.1, -0.2, 0.3, 0, 0, 0;  // spinning in place
  const double h = 1e-3;
  const int n = 20000;
  Eigen::Vector3d sum_g = Eigen::Vector3d::Zero(), sum_a = Eigen::Vector3d::Zero(), sq_g = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    const ImuSample m = imu.measure(k * h, s, h);
    sum_g += m.gyro_B;
    sum_a += m.accel_B;
    sq_g += (m.gyro_B - s.V_B.head<3>() - imu.gyro_bias()).cwiseAbs2();
  }
  // At rest (velocity constant), the accelerometer reads R_WBᵀ g e_z plus its bias.
  const Eigen::Vector3d expected_a = s.X_WB.linear().transpose() * Eigen::Vector3d(0, 0, p.gravity_mps2) + imu.accel_bias();
  const double sigma_a = p.accel_noise_density * std::sqrt(1 / h), sigma_g = p.gyro_noise_density * std::sqrt(1 / h);
  EXPECT_LT((sum_a / n - expected_a).norm(), 5 * sigma_a / std::sqrt(n));
  EXPECT_LT((sum_g / n - s.V_B.head<3>() - imu.gyro_bias()).norm(), 5 * sigma_g / std::sqrt(n));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::sqrt(sq_g[i] / n), sigma_g, 0.05 * sigma_g);
}

TEST(Imu, FeelsTheAccelerationOfTheBody) {
  ImuParams p;
  p.gyro_noise_density = p.accel_noise_density = p.gyro_bias_std = p.accel_bias_std = 0;
  Imu imu(p);
  BodyState s;
  const double h = 1e-3;
  (void)imu.measure(0, s, h);
  s.V_B[3] = 2.0 * h;  // 2 m/s² along x over one step
  const ImuSample m = imu.measure(h, s, h);
  EXPECT_NEAR(m.accel_B.x(), 2.0, 1e-9);
  EXPECT_NEAR(m.accel_B.z(), p.gravity_mps2, 1e-9);
  EXPECT_THROW((void)imu.measure(0, s, 0.0), std::invalid_argument);
}

TEST(Imu, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const auto params_with = [](auto change) {
    return [=] {
      ImuParams p;
      change(p);
      Imu imu(p);
    };
  };
  Imu imu;
  BodyState nan_state;
  nan_state.V_B[4] = kNaN;
  BodyState inf_state;
  inf_state.X_WB.translation().z() = kInf;
  vbic::testing::expect_all_rejected({
      {"gyro noise NaN", params_with([&](auto& p) { p.gyro_noise_density = kNaN; }), "gyro_noise_density"},
      {"accel noise inf", params_with([&](auto& p) { p.accel_noise_density = kInf; }), "accel_noise_density"},
      {"gyro bias -1", params_with([](auto& p) { p.gyro_bias_std = -1; }), "gyro_bias_std"},
      {"accel bias NaN", params_with([&](auto& p) { p.accel_bias_std = kNaN; }), "accel_bias_std"},
      {"gravity -9.81", params_with([](auto& p) { p.gravity_mps2 = -9.81; }), "gravity_mps2"},
      {"dt 0", [&] { (void)imu.measure(0.0, BodyState{}, 0.0); }, "dt_s"},
      {"dt NaN", [&] { (void)imu.measure(0.0, BodyState{}, kNaN); }, "dt_s"},
      {"dt inf", [&] { (void)imu.measure(0.0, BodyState{}, kInf); }, "dt_s"},
      {"dt 1e-320 (its rate overflows)", [&] { (void)imu.measure(0.0, BodyState{}, 1e-320); }, "dt_s"},
      {"t NaN", [&] { (void)imu.measure(kNaN, BodyState{}, 0.001); }, "t_s"},
      {"state NaN", [&] { (void)imu.measure(0.0, nan_state, 0.001); }, "truth"},
      {"state inf", [&] { (void)imu.measure(0.0, inf_state, 0.001); }, "truth"},
  });
}

}  // namespace
}  // namespace vbic::sim
