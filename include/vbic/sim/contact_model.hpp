#pragma once
/// \file
/// The tool–target contact in physical units, and its mapping onto ODE's constraint softness.
/// ODE makes a contact a spring–damper through ERP and CFM (ODE manual, "soft constraint"):
/// for step h, stiffness k and damping c, ERP = h k / (h k + c) and CFM = 1 / (h k + c).
/// At rest the penetration is F / k. Friction is Coulomb with one coefficient μ in every
/// sliding direction (the pyramid's first axis is aligned with the slip velocity).

namespace vbic::sim {

struct ContactParameters {
  double stiffness_N_per_m = 1.0e4;   ///< k: environment stiffness at the tool tip
  double damping_N_s_per_m = 100.0;   ///< c
  double friction_coefficient = 0.3;  ///< μ (Coulomb, ≥ 0)

  /// Throws std::invalid_argument unless k > 0, c ≥ 0 and μ ≥ 0, all finite.
  void validate() const;
};

struct SoftConstraint {
  double erp = 0;
  double cfm = 0;
};

/// ERP and CFM giving the spring–damper (k, c) at step h (s). Throws std::invalid_argument for
/// h that is not finite and > 0, invalid parameters, or h k + c so large or small that ERP or CFM
/// overflow.
[[nodiscard]] SoftConstraint soft_constraint(const ContactParameters& contact, double step_s);

}  // namespace vbic::sim
