#pragma once
/// \file
/// The impedance law with the energy tank paying for every port that can inject energy
/// (docs/control.md, "Which ports the tank powers"): the spring's moving setpoint
/// (`setpoint_power_W`) and, with the damper relative to the setpoint, the damper's moving
/// reference (`reference_damping_power_W`). Both come from the setpoint's motion, so when the
/// tank cannot pay the setpoint moves slower: its twist is scaled by the largest α ∈ [0, 1]
/// the tank can afford this tick, and the caller advances its trajectory clock by α dt.
///
/// Why α has a closed form: the tank's net intake D(α) − P(α) (dissipation minus port power)
/// equals −V_Bᵀ(W_di + W_spring's setpoint part), which is linear in α, c₀ − α c₁ with
/// c₀ = V_Bᵀ K_d V_B ≥ 0, although D and P are each quadratic in α with the relative damper.

#include "vbic/control/energy_tank.hpp"
#include "vbic/control/impedance_controller.hpp"

namespace vbic::control {

struct TankLimitedCommand {
  ImpedanceCommand command;   ///< the law at the granted setpoint twist α V_D
  TankStep tank;              ///< what the tank took in and paid out this tick
  double speed_fraction = 1;  ///< α: the share of the setpoint's speed the tank paid for
};

/// One control tick of length dt (s): the law of impedance_wrench() for the setpoint X_WD
/// moving with α V_D, and the tank step that pays for its ports (the tank never drops below
/// its minimum). Throws std::invalid_argument as impedance_wrench() does, or for dt not > 0.
[[nodiscard]] TankLimitedCommand tank_limited_impedance(const geometry::Posed& X_WB, const geometry::Twistd& V_B,
                                                        const geometry::Posed& X_WD, const geometry::Twistd& V_D,
                                                        const ImpedanceGains& gains, EnergyTank& tank, double dt);

}  // namespace vbic::control
