#pragma once
/// \file
/// An inertial measurement unit at the body's centre of mass, sampled every physics step: the
/// gyroscope reads ω_B, the accelerometer the specific force f_B = R_WBᵀ (a_W + g e_z), each
/// with white noise (given as a density, so the σ per sample follows the rate) and a constant
/// bias drawn once from the seed. What a visual–inertial estimator predicts with between
/// camera frames.

#include "vbic/robot/imu_sample.hpp"
#include "vbic/sim/body_state.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <random>

namespace vbic::sim {

struct ImuParams {
  double gyro_noise_density = 1.7e-4;    ///< rad/s/√Hz (a MEMS IMU of the kind flight controllers carry)
  double accel_noise_density = 2.0e-3;   ///< m/s²/√Hz
  double gyro_bias_std = 1.0e-3;         ///< rad/s, drawn once
  double accel_bias_std = 2.0e-2;        ///< m/s², drawn once
  double gravity_mps2 = 9.81;
  std::uint64_t seed = 11;

  /// Throws std::invalid_argument naming the first field that is not finite and ≥ 0.
  void validate() const;
};

using ImuSample = robot::ImuSample;  // the robot's own sample type: a real IMU's reads the same

class Imu {
 public:
  explicit Imu(const ImuParams& params = {});
  /// The sample at `t_s` for the true state then; the acceleration is the change of the world
  /// velocity since the previous call over `dt_s` (none yet: zero acceleration assumed). Throws
  /// std::invalid_argument for a non-finite time or state, or dt_s not finite and > 0 (with
  /// 1/dt_s finite).
  ImuSample measure(double t_s, const BodyState& truth, double dt_s);
  [[nodiscard]] const Eigen::Vector3d& gyro_bias() const { return gyro_bias_; }
  [[nodiscard]] const Eigen::Vector3d& accel_bias() const { return accel_bias_; }

 private:
  ImuParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Eigen::Vector3d gyro_bias_, accel_bias_;
  Eigen::Vector3d previous_v_W_ = Eigen::Vector3d::Zero();
  bool has_previous_ = false;
};

}  // namespace vbic::sim
