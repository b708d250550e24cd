#include "vbic/planning/timing.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace vbic::planning {
namespace {

std::string num(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

void require_finite_time(double t, const char* what) {
  if (!std::isfinite(t)) {
    throw std::invalid_argument(std::string("PathTiming::") + what +
                                ": expected a finite value, got " + num(t));
  }
}

}  // namespace

void validate(const TimingParams& params) {
  if (!std::isfinite(params.speed_mps) || params.speed_mps <= 0.0) {
    throw std::invalid_argument("TimingParams: expected speed_mps finite and > 0, got " +
                                num(params.speed_mps));
  }
  if (!std::isfinite(params.max_accel_mps2) || params.max_accel_mps2 <= 0.0) {
    throw std::invalid_argument("TimingParams: expected max_accel_mps2 finite and > 0, got " +
                                num(params.max_accel_mps2));
  }
}

std::vector<double> cumulative_chord_length(const std::vector<Eigen::Vector3d>& p) {
  std::vector<double> s(p.size(), 0.0);
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (!p[k].allFinite()) {
      throw std::invalid_argument("cumulative_chord_length: expected finite points, got point " +
                                  std::to_string(k) + " non-finite");
    }
    if (k > 0) s[k] = s[k - 1] + (p[k] - p[k - 1]).norm();
    if (!std::isfinite(s[k])) {
      throw std::invalid_argument("cumulative_chord_length: the length overflows at point " + std::to_string(k) +
                                  " (points beyond ~1e154 m)");
    }
  }
  return s;
}

PathTiming::PathTiming(std::vector<double> arc_length, const TimingParams& params)
    : s_(std::move(arc_length)) {
  validate(params);
  if (s_.size() < 2) {
    throw std::invalid_argument("PathTiming: expected at least 2 arc-length samples, got " +
                                std::to_string(s_.size()));
  }
  for (std::size_t k = 0; k < s_.size(); ++k) {
    if (!std::isfinite(s_[k]) || (k > 0 && s_[k] < s_[k - 1])) {
      throw std::invalid_argument("PathTiming: expected finite non-decreasing arc lengths, got s[" +
                                  std::to_string(k) + "] = " + num(s_[k]) +
                                  (k > 0 ? " after " + num(s_[k - 1]) : std::string()));
    }
  }
  accel_ = params.max_accel_mps2;
  length_ = s_.back() - s_.front();
  // Trapezoid when the ramps (v²/2a each) fit into L; otherwise a triangle peaking at √(aL).
  peak_speed_ = std::min(params.speed_mps, std::sqrt(accel_ * length_));
  ramp_time_ = peak_speed_ / accel_;
  const double cruise_time =
      peak_speed_ > 0.0 ? std::max(0.0, length_ - peak_speed_ * ramp_time_) / peak_speed_ : 0.0;
  duration_ = 2.0 * ramp_time_ + cruise_time;
  if (!std::isfinite(length_)) {
    throw std::invalid_argument("PathTiming: the path's length s[N-1] - s[0] = " + num(s_.back()) + " - " +
                                num(s_.front()) + " overflows");
  }
  if (!std::isfinite(duration_)) {
    throw std::invalid_argument("PathTiming: the duration overflows (length " + num(length_) + " m at speed_mps " +
                                num(params.speed_mps) + ", max_accel_mps2 " + num(params.max_accel_mps2) + ")");
  }
}

double PathTiming::arc_length_at(double t) const {
  require_finite_time(t, "arc_length_at");
  double d = 0.0;
  if (t <= 0.0) {
    d = 0.0;
  } else if (t >= duration_) {
    d = length_;
  } else if (t < ramp_time_) {
    d = 0.5 * accel_ * t * t;
  } else if (t <= duration_ - ramp_time_) {
    d = 0.5 * peak_speed_ * ramp_time_ + peak_speed_ * (t - ramp_time_);
  } else {
    const double left = duration_ - t;
    d = length_ - 0.5 * accel_ * left * left;
  }
  return s_.front() + std::clamp(d, 0.0, length_);
}

double PathTiming::speed_at(double t) const {
  require_finite_time(t, "speed_at");
  if (t <= 0.0 || t >= duration_) return 0.0;
  return std::min({peak_speed_, accel_ * t, accel_ * (duration_ - t)});
}

double PathTiming::accel_at(double t) const {
  require_finite_time(t, "accel_at");
  if (t < 0.0 || t >= duration_) return 0.0;
  if (t < ramp_time_) return accel_;
  if (t < duration_ - ramp_time_) return 0.0;
  return -accel_;
}

double PathTiming::fractional_index_of_arc_length(double s) const {
  require_finite_time(s, "fractional_index_of_arc_length");
  const double last = static_cast<double>(s_.size() - 1);
  if (s >= s_.back()) return last;
  if (s <= s_.front()) s = s_.front();
  // Largest k with s_k ≤ s; s < s_N−1 guarantees k ≤ N − 2 and s_k+1 > s_k.
  const auto k = static_cast<std::size_t>(std::upper_bound(s_.begin(), s_.end(), s) - s_.begin()) - 1;
  const double u = (s - s_[k]) / (s_[k + 1] - s_[k]);
  return static_cast<double>(k) + std::clamp(u, 0.0, std::nextafter(1.0, 0.0));
}

}  // namespace vbic::planning
