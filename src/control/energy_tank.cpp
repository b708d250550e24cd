#include "vbic/control/energy_tank.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace vbic::control {

void EnergyTankParams::validate() const {
  if (!(std::isfinite(initial_J) && std::isfinite(min_J) && std::isfinite(max_J) && 0 < min_J && min_J <= initial_J &&
        initial_J <= max_J)) {
    throw std::invalid_argument("EnergyTankParams: expected 0 < min_J <= initial_J <= max_J, got " +
                                std::to_string(min_J) + ", " + std::to_string(initial_J) + ", " + std::to_string(max_J));
  }
}

EnergyTank::EnergyTank(const EnergyTankParams& params) : params_(params), energy_(params.initial_J) {
  params_.validate();
}

double EnergyTank::state() const { return std::sqrt(2.0 * energy_); }

TankStep EnergyTank::step(double dissipated_W, double requested_W, double dt) {
  if (!(std::isfinite(dissipated_W) && dissipated_W >= 0)) {
    throw std::invalid_argument("EnergyTank::step: dissipated power must be finite and >= 0, got " + std::to_string(dissipated_W));
  }
  if (!std::isfinite(requested_W)) throw std::invalid_argument("EnergyTank::step: requested power must be finite");
  if (!(std::isfinite(dt) && dt > 0)) throw std::invalid_argument("EnergyTank::step: dt must be finite and > 0");
  TankStep s;
  // Energy coming in: the damper's, plus any the ports hand back. β: stop at T_max.
  const double incoming = dissipated_W + std::max(0.0, -requested_W);
  s.stored_W = std::min(incoming, std::max(0.0, (params_.max_J - energy_) / dt));
  s.spilled_W = incoming - s.stored_W;
  energy_ += s.stored_W * dt;
  // Energy going out: granted in full down to T_min, in part beyond (α as a fraction).
  const double demand = std::max(0.0, requested_W);
  const double available_W = std::max(0.0, (energy_ - params_.min_J) / dt);
  s.granted_W = std::min(demand, available_W);
  s.granted_fraction = demand > 0 ? s.granted_W / demand : 1.0;
  energy_ -= s.granted_W * dt;
  // Land exactly on the limits when rounding leaves the energy a hair off them.
  const double eps = 1e-12 * params_.max_J;
  if (energy_ < params_.min_J + eps) energy_ = params_.min_J;
  if (energy_ > params_.max_J - eps) energy_ = params_.max_J;
  return s;
}

}  // namespace vbic::control
