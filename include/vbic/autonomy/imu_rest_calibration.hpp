#pragma once
/// \file
/// The IMU's biases measured before take-off, while the vehicle is at rest at a known attitude:
/// the gyro should read zero and the accelerometer the specific force of gravity, R_WBᵀ g e_z,
/// so the mean of each over the rest period less that is its bias, to within the white noise's
/// σ/√n. What a flight controller does on the ground before arming; it leaves the
/// visual–inertial estimator only a small residual bias to drift on until vision takes over.

#include "vbic/robot/imu_sample.hpp"

#include <Eigen/Core>

namespace vbic::autonomy {

struct ImuBiases {
  Eigen::Vector3d gyro_B = Eigen::Vector3d::Zero();   ///< rad/s
  Eigen::Vector3d accel_B = Eigen::Vector3d::Zero();  ///< m/s²
};

class ImuRestCalibration {
 public:
  /// `R_WB`: the attitude at rest (a rotation); `gravity_mps2` finite and > 0. Throws
  /// std::invalid_argument otherwise.
  ImuRestCalibration(const Eigen::Matrix3d& R_WB, double gravity_mps2 = 9.81);

  /// One sample taken at rest (finite, or std::invalid_argument).
  void add(const robot::ImuSample& sample);
  [[nodiscard]] int samples() const { return count_; }
  /// The biases from the samples so far; throws std::logic_error before the first.
  [[nodiscard]] ImuBiases biases() const;

 private:
  Eigen::Vector3d expected_accel_B_;
  Eigen::Vector3d gyro_sum_ = Eigen::Vector3d::Zero(), accel_sum_ = Eigen::Vector3d::Zero();
  int count_ = 0;
};

}  // namespace vbic::autonomy
