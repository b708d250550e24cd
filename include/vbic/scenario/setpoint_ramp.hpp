#pragma once
/// \file
/// A setpoint that moves from one pose to another at a bounded speed along the SE(3) geodesic
/// X(τ) = X_a exp(s(τ) ξ̂), ξ = log(X_a⁻¹ X_b), s rising linearly from 0 to 1: the approach to
/// a surface (slowly, so the tool meets it at a speed the contact can take) and the retreat.

#include "vbic/scenario/flight_loop.hpp"

namespace vbic::scenario {

/// The ramp from X_WA to X_WB whose translation moves at `speed_mps` and rotation at no more
/// than `angular_speed_radps`; the desired force rises linearly from `force_from_N` to
/// `force_to_N` along it. Returns the source and its duration (s). Throws std::invalid_argument
/// for non-rigid poses or speeds that are not > 0.
struct SetpointRamp {
  SetpointSource source;
  double duration_s = 0;
};
[[nodiscard]] SetpointRamp make_setpoint_ramp(const geometry::Posed& X_WA, const geometry::Posed& X_WB,
                                              double speed_mps, double angular_speed_radps = 0.5,
                                              double force_from_N = 0.0, double force_to_N = 0.0);

}  // namespace vbic::scenario
