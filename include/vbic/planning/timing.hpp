#pragma once
/// \file
/// θ(t) (Sec. II-D): motion along the path's arc length at a constant cruise speed, with a
/// trapezoidal speed profile (triangular when the path is too short to reach the cruise speed).
/// The motion starts and ends at rest.

#include <Eigen/Core>

#include <vector>

namespace vbic::planning {

/// Speed limits for the motion along the path.
struct TimingParams {
  double speed_mps = 0.05;       ///< cruise speed along the path, m/s (> 0)
  double max_accel_mps2 = 0.1;   ///< magnitude of the acceleration/deceleration, m/s² (> 0)
};

/// Throws std::invalid_argument unless both fields are finite and > 0.
void validate(const TimingParams& params);

/// Cumulative chord length s_k of a polyline: s_0 = 0, s_k = s_k−1 + ‖p_k − p_k−1‖ (metres).
/// Throws std::invalid_argument for a non-finite point or a length that overflows.
[[nodiscard]] std::vector<double> cumulative_chord_length(const std::vector<Eigen::Vector3d>& p);

/// Time law s(t) over a sampled path, and its inverse to a fractional sample index.
///
/// Built from the cumulative arc length s_k at samples k = 0..N−1 (metres, finite,
/// non-decreasing, N ≥ 2; s_0 need not be 0). The distance covered is L = s_N−1 − s_0, in
/// duration() seconds: accelerate at a_max to v = min(speed, √(a_max L)), cruise, decelerate.
/// Immutable after construction; safe to share across threads.
class PathTiming {
 public:
  /// Throws std::invalid_argument for an invalid table or params (the message gives the index),
  /// or a length or duration that overflows.
  PathTiming(std::vector<double> arc_length, const TimingParams& params);

  [[nodiscard]] double duration() const { return duration_; }
  [[nodiscard]] double length() const { return length_; }
  /// Peak speed actually reached, m/s: the cruise speed, or √(a_max L) on a short path.
  [[nodiscard]] double peak_speed() const { return peak_speed_; }

  /// s(t) in the table's units (s_0 at t ≤ 0, s_N−1 at t ≥ duration()). Non-finite t throws.
  [[nodiscard]] double arc_length_at(double t) const;
  /// ṡ(t) ≥ 0, m/s; 0 outside [0, duration()].
  [[nodiscard]] double speed_at(double t) const;
  /// s̈(t), m/s²: +a_max, 0 or −a_max (the right-hand value at a phase switch).
  [[nodiscard]] double accel_at(double t) const;

  /// Fractional index k + u (u ∈ [0, 1)) with s = s_k + u (s_k+1 − s_k); N − 1 at the end.
  /// Zero-length segments are skipped: on a run of equal s_k the largest such k is returned.
  /// s outside [s_0, s_N−1] is clamped; non-finite s throws.
  [[nodiscard]] double fractional_index_of_arc_length(double s) const;
  /// fractional_index_of_arc_length(arc_length_at(t)).
  [[nodiscard]] double fractional_index_at(double t) const {
    return fractional_index_of_arc_length(arc_length_at(t));
  }

  [[nodiscard]] const std::vector<double>& arc_length_table() const { return s_; }

 private:
  std::vector<double> s_;
  double accel_;
  double length_;
  double peak_speed_;
  double ramp_time_;   // time to reach peak speed
  double duration_;
};

}  // namespace vbic::planning
