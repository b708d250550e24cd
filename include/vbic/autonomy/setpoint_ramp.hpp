#pragma once
/// \file
/// A setpoint that moves from one pose to another at a bounded speed along the SE(3) geodesic
/// X(τ) = X_a exp(s(τ) ξ̂), ξ = log(X_a⁻¹ X_b), s rising linearly from 0 to 1: the approach to
/// a surface (slowly, so the tool meets it at a speed the contact can take) and the retreat.

#include "vbic/planning/setpoint.hpp"

namespace vbic::autonomy {

/// The ramp from X_WA to X_WB whose translation moves at `speed_mps` and rotation at no more
/// than `angular_speed_radps`; the desired force rises linearly from `force_from_N` to
/// `force_to_N` along it. Returns the source and its duration (s). Throws std::invalid_argument
/// for poses that are not finite rigid motions within ±1e6 m, speeds that are not finite and > 0,
/// non-finite forces, or a duration that overflows. The source throws std::invalid_argument for
/// a non-finite τ.
struct SetpointRamp {
  planning::SetpointSource source;
  double duration_s = 0;
};
[[nodiscard]] SetpointRamp make_setpoint_ramp(const geometry::Posed& X_WA, const geometry::Posed& X_WB,
                                              double speed_mps, double angular_speed_radps = 0.5,
                                              double force_from_N = 0.0, double force_to_N = 0.0);

/// The press after the first touch: from X_WA (the setpoint where the tool touched, pressing
/// nothing) to X_WB (the first footpoint's X_WD, where the spring presses with force_to_N)
/// along the geodesic. The pressing force is to rise as F(τ) = f_from + g(τ) (f_to − f_from),
/// g = 3u² − 2u³, u = τ / rise_s: it starts at f_from at once (a preload that holds the tool
/// against its rebound from the touch) and rises smoothly to f_to. The geodesic's fraction σ(τ)
/// is the first-order lag of F / f_to with time constant `lag_s`: lag_s σ' + σ = F / f_to, σ(0) = 0.
///
/// Why the lag: in contact the tool barely moves, and a spring K with a damper K_d relative to
/// the setpoint then presses with K δ + K_d δ' (δ the setpoint's depth). A plain ramp of δ
/// overshoots by K_d δ' where it stops; with lag_s = K_d / K the pressing force is F itself,
/// monotone, with no overshoot. σ → 1 exponentially after rise_s; `duration_s` is
/// rise_s + 5 lag_s (σ within e⁻⁵ of 1), and the source is defined for every τ.
/// Throws std::invalid_argument for poses as make_setpoint_ramp, rise_s not finite and > 0, lag_s
/// not finite and >= 0, a rise so short against the lag that the profile overflows, or forces not
/// 0 <= force_from_N <= force_to_N with force_to_N > 0 (finite). The source rejects a non-finite τ.
[[nodiscard]] SetpointRamp make_press_ramp(const geometry::Posed& X_WA, const geometry::Posed& X_WB, double rise_s,
                                           double lag_s, double force_from_N, double force_to_N);

}  // namespace vbic::autonomy
