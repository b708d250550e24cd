#include "vbic/autonomy/imu_rest_calibration.hpp"

#include "vbic/geometry/so3.hpp"

#include <cmath>
#include <stdexcept>

namespace vbic::autonomy {

ImuRestCalibration::ImuRestCalibration(const Eigen::Matrix3d& R_WB, double gravity_mps2) {
  if (!R_WB.allFinite() || !geometry::is_rotation(R_WB)) {
    throw std::invalid_argument("ImuRestCalibration: R_WB must be a rotation matrix");
  }
  if (!(std::isfinite(gravity_mps2) && gravity_mps2 > 0)) {
    throw std::invalid_argument("ImuRestCalibration: gravity_mps2 must be finite and > 0");
  }
  expected_accel_B_ = R_WB.transpose() * Eigen::Vector3d(0, 0, gravity_mps2);
}

void ImuRestCalibration::add(const robot::ImuSample& sample) {
  if (!sample.gyro_B.allFinite() || !sample.accel_B.allFinite()) {
    throw std::invalid_argument("ImuRestCalibration::add: the sample must be finite");
  }
  gyro_sum_ += sample.gyro_B;
  accel_sum_ += sample.accel_B;
  ++count_;
}

ImuBiases ImuRestCalibration::biases() const {
  if (count_ == 0) throw std::logic_error("ImuRestCalibration::biases: no samples yet");
  ImuBiases b;
  b.gyro_B = gyro_sum_ / count_;
  b.accel_B = accel_sum_ / count_ - expected_accel_B_;
  return b;
}

}  // namespace vbic::autonomy
