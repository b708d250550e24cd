#pragma once
/// \file
/// Energy tank that keeps the closed loop passive (Ferraguti/Secchi style, shared/docs/
/// equations.md): it stores the energy the damping injection dissipates and pays for the
/// ports that would otherwise inject energy (a moving desired pose, a force-tracking term).
/// Energies in joules, powers in watts.
///
/// Bookkeeping is done on the stored energy T = ½ x_t² directly, so the balance
/// T_k+1 = T_k + Δt (β P_dissipated − P_granted) holds to rounding (the energy is snapped onto
/// T_min or T_max when within 1e-12 T_max of them); the tank
/// state x_t = √(2T) is derived. A request is granted in full while the tank stays at or above
/// T_min, and only in part (the `granted_fraction` the controller must scale its port by) when
/// it would go below: the tank never drops below T_min. Above T_max it stops filling (β = 0).

namespace vbic::control {

struct EnergyTankParams {
  double initial_J = 100.0;
  double min_J = 5.0;
  double max_J = 500.0;
  /// Throws std::invalid_argument unless 0 < min_J <= initial_J <= max_J, all finite.
  void validate() const;
};

struct TankStep {
  double granted_fraction = 1.0;  ///< share of the requested port power the tank pays, [0, 1]
  double granted_W = 0.0;         ///< power paid out this step
  double stored_W = 0.0;          ///< dissipated power taken in this step (0 when full)
  double spilled_W = 0.0;         ///< incoming power the full tank could not store (lost as heat)
};

class EnergyTank {
 public:
  explicit EnergyTank(const EnergyTankParams& params = {});

  /// One step of length dt (s): the damper dissipated `dissipated_W` (≥ 0) into the tank; the
  /// non-passive ports request `requested_W` from it (their power flowing into the robot; a
  /// negative request returns energy and is stored like dissipation). Throws
  /// std::invalid_argument for non-finite values, dt <= 0 or a negative dissipation.
  TankStep step(double dissipated_W, double requested_W, double dt);

  [[nodiscard]] double energy_J() const { return energy_; }
  [[nodiscard]] double state() const;  ///< x_t = √(2 T)
  [[nodiscard]] bool empty() const { return energy_ <= params_.min_J; }
  [[nodiscard]] const EnergyTankParams& params() const { return params_; }

 private:
  EnergyTankParams params_;
  double energy_;
};

}  // namespace vbic::control
