#include "vbic/sim/motion_capture.hpp"

#include "vbic/geometry/so3.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace vbic::sim {

void MotionCaptureParams::validate() const {
  auto non_negative = [](double v, const char* name) {
    if (!(std::isfinite(v) && v >= 0)) {
      throw std::invalid_argument(std::string("MotionCaptureParams: ") + name + " must be finite and >= 0, got " +
                                  std::to_string(v));
    }
  };
  if (!(std::isfinite(rate_hz) && rate_hz > 0)) {
    throw std::invalid_argument("MotionCaptureParams: rate_hz must be > 0, got " + std::to_string(rate_hz));
  }
  non_negative(latency_s, "latency_s");
  non_negative(position_noise_m, "position_noise_m");
  non_negative(attitude_noise_rad, "attitude_noise_rad");
  non_negative(linear_velocity_noise_mps, "linear_velocity_noise_mps");
  non_negative(angular_velocity_noise_radps, "angular_velocity_noise_radps");
}

MotionCapture::MotionCapture(const MotionCaptureParams& params) : params_(params), rng_(params.seed) {
  params_.validate();
}

BodyState MotionCapture::corrupt(const BodyState& truth) {
  auto gaussian3 = [this](double sigma) {
    return Eigen::Vector3d(sigma * normal_(rng_), sigma * normal_(rng_), sigma * normal_(rng_));
  };
  BodyState measured = truth;
  measured.X_WB.translation() += gaussian3(params_.position_noise_m);
  measured.X_WB.linear() = truth.X_WB.linear() * geometry::exp_so3(gaussian3(params_.attitude_noise_rad));
  measured.V_B.head<3>() += gaussian3(params_.angular_velocity_noise_radps);
  measured.V_B.tail<3>() += gaussian3(params_.linear_velocity_noise_mps);
  return measured;
}

void MotionCapture::observe(double t_s, const BodyState& truth) {
  if (!std::isfinite(t_s)) throw std::invalid_argument("MotionCapture::observe: time must be finite");
  if (!truth.X_WB.matrix().allFinite() || !truth.V_B.allFinite()) {
    throw std::invalid_argument("MotionCapture::observe: the truth state must be finite");
  }
  const double period = 1.0 / params_.rate_hz;
  // A small tolerance so that a 1 kHz physics clock hits a 250 Hz capture tick exactly.
  if (t_s + 1e-9 < next_sample_s_) return;
  pending_.push_back({t_s, corrupt(truth)});
  next_sample_s_ += period;
  if (next_sample_s_ + 1e-9 < t_s) next_sample_s_ = t_s + period;  // a gap in the feed: resume from now
  // Keep what is still in flight plus the newest delivered sample.
  while (pending_.size() > 2 && pending_[1].stamp_s + params_.latency_s <= t_s + 1e-12) pending_.pop_front();
}

const MotionCapture::Sample* MotionCapture::find(double t_s) const {
  // A NaN time would compare false with every stamp and read as "nothing delivered yet".
  if (!std::isfinite(t_s)) throw std::invalid_argument("MotionCapture::latest: t_s must be finite");
  const Sample* best = nullptr;
  for (const Sample& s : pending_) {
    if (s.stamp_s + params_.latency_s <= t_s + 1e-12) best = &s;
  }
  return best;
}

std::optional<BodyState> MotionCapture::latest(double t_s) const {
  if (const Sample* s = find(t_s)) return s->state;
  return std::nullopt;
}

std::optional<double> MotionCapture::latest_stamp(double t_s) const {
  if (const Sample* s = find(t_s)) return s->stamp_s;
  return std::nullopt;
}

}  // namespace vbic::sim
