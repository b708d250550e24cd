#include "vbic/autonomy/imu_rest_calibration.hpp"

#include "vbic/geometry/so3.hpp"

#include "vbic/sim/imu.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cmath>
#include <stdexcept>

namespace vbic::autonomy {
namespace {

TEST(ImuRestCalibration, RecoversTheDrawnBiasesWithinTheNoise) {
  sim::ImuParams params;
  params.seed = 5;
  params.accel_bias_std = 0.05;
  params.gyro_bias_std = 2e-3;
  sim::Imu imu(params);
  sim::BodyState rest;  // tilted and yawed, not moving
  rest.X_WB.linear() = geometry::exp_so3(Eigen::Vector3d(0.1, -0.2, 1.3));
  rest.X_WB.translation() = Eigen::Vector3d(1, 2, 0.3);
  ImuRestCalibration calibration(rest.X_WB.linear(), params.gravity_mps2);
  const double h = 1e-3;
  const int n = 2000;
  for (int k = 0; k < n; ++k) calibration.add(imu.measure(k * h, rest, h));
  EXPECT_EQ(calibration.samples(), n);
  const ImuBiases b = calibration.biases();
  // White noise of density q sampled at 1/h has σ = q/√h per sample; the mean of n has σ/√n.
  const double accel_sigma = params.accel_noise_density / std::sqrt(h) / std::sqrt(n);
  const double gyro_sigma = params.gyro_noise_density / std::sqrt(h) / std::sqrt(n);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(b.accel_B[i], imu.accel_bias()[i], 4 * accel_sigma) << i;
    EXPECT_NEAR(b.gyro_B[i], imu.gyro_bias()[i], 4 * gyro_sigma) << i;
  }
  // The biases drawn are far larger than what is left: the calibration removes them.
  EXPECT_GT(imu.accel_bias().norm(), 20 * accel_sigma);
}

TEST(ImuRestCalibration, RejectsBadInput) {
  EXPECT_THROW(ImuRestCalibration(Eigen::Matrix3d::Zero()), std::invalid_argument);
  EXPECT_THROW(ImuRestCalibration(Eigen::Matrix3d::Identity(), 0.0), std::invalid_argument);
  ImuRestCalibration calibration(Eigen::Matrix3d::Identity());
  EXPECT_THROW((void)calibration.biases(), std::logic_error);
  sim::ImuSample bad;
  bad.accel_B.x() = NAN;
  EXPECT_THROW(calibration.add(bad), std::invalid_argument);
}

TEST(ImuRestCalibration, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  ImuRestCalibration calibration(Eigen::Matrix3d::Identity());
  sim::ImuSample nan_sample;
  nan_sample.gyro_B.x() = kNaN;
  sim::ImuSample inf_sample;
  inf_sample.accel_B.z() = kInf;
  vbic::testing::expect_all_rejected({
      {"R NaN", [] { ImuRestCalibration c(Eigen::Matrix3d::Constant(kNaN)); }, "R_WB"},
      {"R scaled", [] { ImuRestCalibration c(Eigen::Matrix3d::Identity() * 2.0); }, "R_WB"},
      {"R zero", [] { ImuRestCalibration c(Eigen::Matrix3d::Zero()); }, "R_WB"},
      {"gravity NaN", [] { ImuRestCalibration c(Eigen::Matrix3d::Identity(), kNaN); }, "gravity_mps2"},
      {"gravity 0", [] { ImuRestCalibration c(Eigen::Matrix3d::Identity(), 0.0); }, "gravity_mps2"},
      {"gravity inf", [] { ImuRestCalibration c(Eigen::Matrix3d::Identity(), kInf); }, "gravity_mps2"},
      {"sample NaN", [&] { calibration.add(nan_sample); }, "finite"},
      {"sample inf", [&] { calibration.add(inf_sample); }, "finite"},
  });
  EXPECT_EQ(calibration.samples(), 0);
  vbic::testing::expect_rejected<std::logic_error>({"biases before any sample", [&] { (void)calibration.biases(); }, "no samples"});
}

}  // namespace
}  // namespace vbic::autonomy
