#include "vbic/sim/contact_model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace vbic::sim {

void ContactParameters::validate() const {
  auto fail = [](const std::string& what, double got) {
    throw std::invalid_argument("ContactParameters: " + what + ", got " + std::to_string(got));
  };
  if (!(std::isfinite(stiffness_N_per_m) && stiffness_N_per_m > 0)) fail("stiffness_N_per_m must be > 0", stiffness_N_per_m);
  if (!(std::isfinite(damping_N_s_per_m) && damping_N_s_per_m >= 0)) fail("damping_N_s_per_m must be >= 0", damping_N_s_per_m);
  if (!(std::isfinite(friction_coefficient) && friction_coefficient >= 0)) {
    fail("friction_coefficient must be >= 0", friction_coefficient);
  }
}

SoftConstraint soft_constraint(const ContactParameters& contact, double step_s) {
  contact.validate();
  if (!(std::isfinite(step_s) && step_s > 0)) {
    throw std::invalid_argument("soft_constraint: step_s must be > 0, got " + std::to_string(step_s));
  }
  const double hk = step_s * contact.stiffness_N_per_m;
  const double denominator = hk + contact.damping_N_s_per_m;
  const SoftConstraint soft{hk / denominator, 1.0 / denominator};
  if (!(std::isfinite(soft.erp) && std::isfinite(soft.cfm))) {
    throw std::invalid_argument("soft_constraint: ERP and CFM overflow for step_s " + std::to_string(step_s) +
                                " and stiffness " + std::to_string(contact.stiffness_N_per_m) + " N/m (h k + c = " +
                                std::to_string(denominator) + ")");
  }
  return soft;
}

}  // namespace vbic::sim
