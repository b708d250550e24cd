#pragma once
/// \file
/// The tool's force/torque sensor: the true contact wrench at the tip (sim::ContactReading::W_E,
/// on the tool, about E, in E) through a first-order low-pass of `bandwidth_hz` (a strain gauge's
/// filter and its electronics), plus, on the force channels, a constant bias drawn once from the
/// seed and white noise per sample:
///   y_k = y_{k−1} + (1 − e^{−2π f_c h}) (W_true − y_{k−1}),   reading = y_k + (0; b + σ w_k).
/// The torque channels are filtered but neither biased nor noisy: nothing reads them.
/// The defaults are an ideal sensor: the reading is the true wrench, bit for bit.

#include "vbic/geometry/se3.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <random>

namespace vbic::sim {

struct ForceSensorParams {
  double noise_std_N = 0.0;   ///< σ of the white noise per sample on each force axis, [0, 100] N
  double bias_std_N = 0.0;    ///< σ of the constant bias on each force axis (drawn once), [0, 100] N
  double bandwidth_hz = 0.0;  ///< first-order low-pass corner; 0: none (the true wrench), else (0, 1e5] Hz
  std::uint64_t seed = 13;

  /// Throws std::invalid_argument naming the first value out of range.
  void validate() const;
  [[nodiscard]] bool ideal() const { return noise_std_N == 0 && bias_std_N == 0 && bandwidth_hz == 0; }
};

class ForceSensor {
 public:
  /// Throws std::invalid_argument for invalid params.
  explicit ForceSensor(const ForceSensorParams& params = {});
  /// One sample of the period of length dt_s (s) for the true wrench then; the first sample
  /// starts the filter at the true wrench. Throws std::invalid_argument for a non-finite wrench
  /// or dt_s not finite and > 0.
  geometry::Wrenchd measure(const geometry::Wrenchd& W_E_true, double dt_s);
  [[nodiscard]] const Eigen::Vector3d& bias_N() const { return bias_N_; }

 private:
  ForceSensorParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Eigen::Vector3d bias_N_ = Eigen::Vector3d::Zero();
  geometry::Wrenchd filtered_ = geometry::Wrenchd::Zero();
  bool started_ = false;
};

}  // namespace vbic::sim
