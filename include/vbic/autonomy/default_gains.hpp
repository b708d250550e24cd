#pragma once
/// \file
/// Impedance gains for the two regimes of a mission, in physical units (docs/control.md gives
/// the reasoning). Free flight: a soft, critically damped translational spring, so a 0.5 m
/// step stays inside the thrust envelope without overshoot. Interaction: soft along x_D (into
/// the surface; f_d = K_t,x δ_off), stiff tangentially so friction (μ f_d) lags the tool by
/// millimetres, damping relative to the moving setpoint so the slide itself causes no lag.

#include "vbic/control/impedance_controller.hpp"
#include "vbic/robot/multirotor.hpp"

namespace vbic::autonomy {

struct GainChoice {
  double translational_N_per_m = 25.0;        ///< free flight, every axis
  double rotational_N_m_per_rad = 25.0;
  double damping_ratio = 1.0;
  double normal_N_per_m = 60.0;               ///< interaction: along x_D
  double tangential_N_per_m = 400.0;          ///< interaction: along y_D, z_D
  double interaction_damping_ratio = 0.8;
};

/// Both throw std::invalid_argument for an invalid robot or a GainChoice field that is not
/// finite and >= 0 (naming it), or gains that end up invalid (ImpedanceGains::validate).
[[nodiscard]] control::ImpedanceGains free_flight_gains(const robot::MultirotorDescription& robot,
                                                        const GainChoice& choice = {});
[[nodiscard]] control::ImpedanceGains interaction_gains(const robot::MultirotorDescription& robot,
                                                        const GainChoice& choice = {});

/// K_t,x of gains in contact: the stiffness along x̂_D (into the surface) that turns δ_off into
/// the force, f_d = K_t,x δ_off (eq. (8)). The one source of planning::InteractionParams'
/// stiffness, so that the plan's offset presses with the force the controller will give.
/// Throws std::invalid_argument for invalid gains.
[[nodiscard]] double normal_stiffness_N_per_m(const control::ImpedanceGains& gains);

}  // namespace vbic::autonomy
