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
///
/// Random unknowns, optionally (all zero by default, which leaves the worst-case check as it was):
///   - a Gaussian force at the centre of mass, σ_w per axis (wind gusts): rotor i moves by a
///     Gaussian of σ_w ‖(M⁻¹)_{i,f}‖ (the force's direction in B does not matter: it is isotropic);
///   - the controller's own corrections to a noisy state estimate, σ_c,i per rotor
///     (correction_std_N() below);
/// independent, so they add in variance: the shift is k √((σ_w ‖(M⁻¹)_{i,f}‖)² + σ_c,i²), k σ.

#include "vbic/control/impedance_controller.hpp"
#include "vbic/robot/multirotor.hpp"

#include <Eigen/Core>

namespace vbic::control {

/// The bounded unknowns of one contact sample (all ≥ 0, finite).
struct EnvelopeUncertainty {
  double force_at_com_N = 0.0;   ///< norm bound of an unknown force at the centre of mass (wind, m·a)
  double friction_N = 0.0;       ///< norm bound of the tangential friction at the tip (μ f_n)
  double gust_std_N = 0.0;       ///< σ_w per axis of a Gaussian force at the centre of mass
  Eigen::VectorXd correction_std_N;  ///< σ_c,i per rotor (empty: none)
  double sigmas = 3.0;           ///< k: how many σ of the random shift the margin keeps, in [0, 10]
};

/// The noise of the state the controller is given (motion capture or an estimate), σ per axis,
/// isotropic: position (m), attitude (rad, rotation vector), linear (m/s) and angular (rad/s) velocity.
struct StateNoise {
  double position_m = 0.0;
  double attitude_rad = 0.0;
  double linear_velocity_mps = 0.0;
  double angular_velocity_radps = 0.0;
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

  /// σ_c per rotor (N): the thrust the impedance law's corrections ask for when the state it is
  /// given carries `noise`, one independent sample per tick. Linearised at the setpoint with the
  /// tool frame along D: W_B = −(spring at E, moved to B) δx − K_d δV, λ = M⁻¹ W_B, so
  /// Σ_λ = M⁻¹ (A Σ_x Aᵀ + K_d Σ_V K_dᵀ) M⁻ᵀ. It is the open loop's share (what the law does with
  /// each noisy sample); the closed loop's response to it adds to it, and gravity compensation
  /// turning with the attitude noise (m g σ_θ, 0.025 N here) is left out. Throws std::invalid_argument
  /// for invalid gains or noise that is negative or not finite.
  [[nodiscard]] Eigen::VectorXd correction_std_N(const ImpedanceGains& gains, const StateNoise& noise) const;

  [[nodiscard]] int rotors() const { return static_cast<int>(M_inv_.rows()); }

 private:
  Eigen::Matrix<double, 6, 6> M_inv_;
  Eigen::Vector3d p_BE_;
  double mass_kg_, gravity_, min_thrust_, max_thrust_;
};

}  // namespace vbic::control
