#pragma once
/// \file
/// A motion-capture system as the paper's experiments used (Sec. IV): it samples the body's
/// true state at its own rate, delivers each sample after a latency, with Gaussian noise on
/// position, attitude (a random rotation vector) and twist. Seeded, so runs repeat exactly.

#include "vbic/sim/body_state.hpp"

#include <cstdint>
#include <deque>
#include <optional>
#include <random>

namespace vbic::sim {

struct MotionCaptureParams {
  double rate_hz = 250.0;
  double latency_s = 0.005;
  double position_noise_m = 2.0e-4;          ///< σ per axis
  double attitude_noise_rad = 1.0e-3;        ///< σ per axis of the rotation-vector error
  double linear_velocity_noise_mps = 5.0e-3;
  double angular_velocity_noise_radps = 5.0e-3;
  std::uint64_t seed = 7;

  /// Throws std::invalid_argument unless the rate is > 0 and the rest finite and ≥ 0.
  void validate() const;
};

class MotionCapture {
 public:
  explicit MotionCapture(const MotionCaptureParams& params = {});

  /// Feeds the true state at simulation time `t_s` (call every physics step, t increasing);
  /// a sample is taken whenever the capture clock ticks. Throws std::invalid_argument for a
  /// non-finite time or state.
  void observe(double t_s, const BodyState& truth);
  /// The newest sample whose latency has elapsed by `t_s`, or nothing yet. Throws
  /// std::invalid_argument for a non-finite t_s (as latest_stamp does).
  [[nodiscard]] std::optional<BodyState> latest(double t_s) const;
  /// Time at which the returned sample was taken (the state's age is t − stamp).
  [[nodiscard]] std::optional<double> latest_stamp(double t_s) const;

 private:
  struct Sample {
    double stamp_s;
    BodyState state;
  };
  BodyState corrupt(const BodyState& truth);
  [[nodiscard]] const Sample* find(double t_s) const;

  MotionCaptureParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::deque<Sample> pending_;
  double next_sample_s_ = 0.0;
};

}  // namespace vbic::sim
