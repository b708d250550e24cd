#include "vbic/control/tank_limited_impedance.hpp"

#include <cmath>
#include <stdexcept>

namespace vbic::control {

TankLimitedCommand tank_limited_impedance(const geometry::Posed& X_WB, const geometry::Twistd& V_B,
                                          const geometry::Posed& X_WD, const geometry::Twistd& V_D,
                                          const ImpedanceGains& gains, EnergyTank& tank, double dt) {
  if (!(std::isfinite(dt) && dt > 0)) throw std::invalid_argument("tank_limited_impedance: dt must be finite and > 0");
  TankLimitedCommand out;
  out.command = impedance_wrench(X_WB, V_B, X_WD, V_D, gains);
  // Net intake at full speed, c₀ − c₁; at α: c₀ − α c₁. The tank must stay at or above T_min.
  const double c0 = V_B.dot(gains.damping * V_B);
  const double c1 = c0 - out.command.dissipated_W + out.command.port_power_W();
  const double affordable_W = c0 + (tank.energy_J() - tank.params().min_J) / dt;
  if (c1 > affordable_W) {
    out.speed_fraction = std::max(0.0, affordable_W / c1);
    out.command = impedance_wrench(X_WB, V_B, X_WD, geometry::Twistd(out.speed_fraction * V_D), gains);
  }
  out.tank = tank.step(out.command.dissipated_W, out.command.port_power_W(), dt);
  // α was chosen so the tank pays in full; only rounding at T_min can leave a sliver unpaid.
  out.speed_fraction *= out.tank.granted_fraction;
  return out;
}

}  // namespace vbic::control
