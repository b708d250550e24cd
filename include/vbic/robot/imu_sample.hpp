#pragma once
/// \file
/// One sample of an inertial measurement unit at the body's centre of mass: what a
/// visual–inertial estimator integrates, from a real IMU or the simulated one (sim::ImuSample
/// is this type).
#include <Eigen/Core>

namespace vbic::robot {

struct ImuSample {
  double time_s = 0;
  Eigen::Vector3d gyro_B = Eigen::Vector3d::Zero();   ///< rad/s
  Eigen::Vector3d accel_B = Eigen::Vector3d::Zero();  ///< specific force f_B = R_WBᵀ (a_W + g e_z), m/s²
};

}  // namespace vbic::robot
