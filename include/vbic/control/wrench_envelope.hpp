#pragma once
/// \file
/// The hexarotor's wrench envelope in contact: the rotor thrusts a quasi-static contact pose
/// asks for, and how far each rotor stays from its limits once the uncertainties are added.
///
/// For a body attitude R_WB pressing the tool tip E on a surface with the force f_W (what the
/// tool exerts on the surface, W), the rotors must deliver, in B about the centre of mass,
///   f_B = R_BW (m g e_z + f_W),   τ_B = p_BE × (R_BW f_W),
/// i.e. hold the weight and push back against the surface's reaction at the tip. The thrusts
/// are λ = M⁻¹ W (M square, control/allocation.hpp). Three bounded unknowns move them:
///   - a force of norm ≤ d at the centre of mass (wind: the declared gust σ times a factor;
///     the trajectory's acceleration times the mass): rotor i moves by ≤ d ‖(M⁻¹)_{i,f}‖;
///   - friction at the tip, in the surface's tangent plane, of norm ≤ μ f_n, any direction:
///     rotor i moves by ≤ μ f_n ‖P_t (M⁻¹_i J)ᵀ‖ with J = [p_BE×; I], P_t the tangent projector;
///   - nothing else (the controller's corrections are the margin left over).
/// margin_i = min(λ_i − λ_min, λ_max − λ_i) − (those shifts): the thrust rotor i has left in the
/// worst case. A pose is inside the envelope when every margin is ≥ the margin asked for.

#include "vbic/robot/multirotor.hpp"

#include <Eigen/Core>

namespace vbic::control {

/// The bounded unknowns of one contact sample (all ≥ 0, finite).
struct EnvelopeUncertainty {
  double force_at_com_N = 0.0;   ///< norm bound of an unknown force at the centre of mass (wind, m·a)
  double friction_N = 0.0;       ///< norm bound of the tangential friction at the tip (μ f_n)
};

struct EnvelopeCheck {
  Eigen::VectorXd thrusts_N;     ///< λ nominal (may lie outside the limits)
  Eigen::VectorXd margin_N;      ///< per rotor, worst case (negative: that rotor saturates)
  double worst_margin_N = 0.0;   ///< min over rotors
  int worst_rotor = 0;           ///< index (0-based) of the rotor with the least margin
  bool worst_at_upper = false;   ///< true: it runs into max thrust, false: into min thrust
};

class WrenchEnvelope {
 public:
  /// Throws std::invalid_argument for an invalid description or one that is not fully actuated
  /// (as control::WrenchAllocator).
  explicit WrenchEnvelope(const robot::MultirotorDescription& robot, double gravity_mps2 = 9.81);

  /// The margins for body attitude R_WB (a rotation), the force f_W the tool exerts on the
  /// surface (W), the surface's unit normal n_W (W, for the friction's tangent plane) and the
  /// unknowns. Throws std::invalid_argument for a non-finite or non-rotation R_WB, a non-finite
  /// f_W or one beyond 1e6 N, a normal that is not unit, or an uncertainty that is negative or
  /// not finite.
  [[nodiscard]] EnvelopeCheck check(const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& f_W,
                                    const Eigen::Vector3d& n_W, const EnvelopeUncertainty& unknowns) const;

  [[nodiscard]] int rotors() const { return static_cast<int>(M_inv_.rows()); }

 private:
  Eigen::Matrix<double, 6, 6> M_inv_;
  Eigen::Vector3d p_BE_;
  double mass_kg_, gravity_, min_thrust_, max_thrust_;
};

}  // namespace vbic::control
