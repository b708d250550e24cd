#pragma once
/// \file
/// Discretizing γ_d into the points ξ_des,k handed to the directed projection (Sec. II-B).

#include "vbic/planning/curve.hpp"

#include <Eigen/Core>

#include <vector>

namespace vbic::planning {

/// One sample of a curve: its parameter and position γ_d(θ) (metres, curve plane).
struct CurveSample {
  double theta = 0.0;
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
};

/// Upper bound on the samples one call may produce, so a typo (spacing 1e-9) fails fast
/// instead of exhausting memory.
inline constexpr long long kMaxCurveSamples = 10'000'000;

/// `count` samples evenly spaced in θ (hence in arc length for arc-length parameterized curves).
/// Open curves: θ_begin and θ_end both included. Closed curves (`is_closed()`): θ_k =
/// θ_begin + k (θ_end − θ_begin)/count, so the end point, equal to the first, is not repeated.
/// Throws std::invalid_argument unless 2 ≤ count ≤ kMaxCurveSamples.
[[nodiscard]] std::vector<CurveSample> sample_by_count(const Curve& curve, int count);

/// Samples evenly spaced in arc length. The arc length L is integrated numerically (composite
/// 5-point Gauss–Legendre, refined until it changes by < 1e-13 L). The spacing actually used is
/// L/n ≤ spacing_m with n = ceil(L/spacing_m), so the samples are exactly even: open curves get
/// n + 1 samples including both ends; closed curves get n (at least 2), the end not repeated.
/// Throws std::invalid_argument unless spacing_m is finite and > 0 and the sample count is
/// at most kMaxCurveSamples.
[[nodiscard]] std::vector<CurveSample> sample_by_spacing(const Curve& curve, double spacing_m);

/// Arc length of the whole curve, metres (same quadrature as `sample_by_spacing`).
[[nodiscard]] double curve_length(const Curve& curve);

}  // namespace vbic::planning
