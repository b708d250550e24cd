#pragma once
/// \file
/// The energy-based impedance control law on SE(3) (seed paper Sec. II-D, ref. [20]):
/// W_c = W_es + W_di, with the energy-shaping part W_es = Ad_{X_EB}ᵀ W_spring + W_g (the
/// spatial spring between E and D, plus gravity compensation) and the damping injection
/// W_di = −K_d V_B (a damper to the inertial frame, or to the moving setpoint). All wrenches
/// and twists angular part first. The energy tank is the caller's: `setpoint_power_W` is what
/// the setpoint's motion asks of it, and the trajectory playback slows the setpoint by the
/// tank's granted fraction. Frames: W world (z up), B body (at the centre of mass), E tool tip, D desired.

#include "vbic/control/spatial_spring.hpp"
#include "vbic/geometry/se3.hpp"

#include <Eigen/Core>

namespace vbic::control {

struct ImpedanceGains {
  SpringStiffness stiffness;                                       ///< in D's axes
  Eigen::Matrix<double, 6, 6> damping = Eigen::Matrix<double, 6, 6>::Zero();  ///< K_d on V_B: N·m·s/rad, N·s/m
  double mass_kg = 0;
  double gravity_mps2 = 9.81;
  geometry::Posed X_BE = geometry::Posed::Identity();  ///< the tool tip in the body frame
  /// false: the damper pulls towards the inertial frame (W_di = −K_d V_B, the paper's);
  /// true: towards the moving setpoint (W_di = −K_d (V_B − Ad_{X_BD} V_D)), no lag behind it.
  bool damp_relative_to_setpoint = false;

  /// Throws std::invalid_argument unless all is finite, the mass positive, the damping
  /// symmetric positive semi-definite, and X_BE a rigid motion.
  void validate() const;
};

struct ImpedanceCommand {
  geometry::Wrenchd W_B = geometry::Wrenchd::Zero();          ///< the commanded body wrench W_c, in B
  geometry::Wrenchd W_spring_B = geometry::Wrenchd::Zero();   ///< the spring's share, moved to B
  geometry::Wrenchd W_gravity_B = geometry::Wrenchd::Zero();  ///< gravity compensation, in B
  geometry::Wrenchd W_damping_B = geometry::Wrenchd::Zero();  ///< damping injection, in B
  geometry::Posed X_DE = geometry::Posed::Identity();         ///< the spring's elongation
  double spring_energy_J = 0;
  double dissipated_W = 0;      ///< (V_B − V_ref)ᵀ K_d (V_B − V_ref) ≥ 0: what the damper takes out (to an energy tank)
  double setpoint_power_W = 0;  ///< power a moving desired frame puts into the spring (a tank port)
  /// Power the damper's moving reference puts into the body, V_refᵀ W_di = −V_refᵀ K_d (V_B − V_ref)
  /// (a tank port; 0 for the damper to the inertial frame). The damper's total power on the
  /// body is this minus `dissipated_W`.
  double reference_damping_power_W = 0;

  /// Everything the controller's non-passive ports put in: what an energy tank must pay.
  [[nodiscard]] double port_power_W() const { return setpoint_power_W + reference_damping_power_W; }
};

/// The control law for the body at X_WB with body twist V_B (B relative to W, in B), and the
/// desired frame X_WD moving with body twist V_D (D relative to W, in D).
/// Throws std::invalid_argument for non-finite input, poses whose rotations are not
/// orthonormal or whose positions are beyond ±1e6 m (geometry::kMaxCoordinate_m), invalid
/// gains, or inputs so large that the command overflows.
[[nodiscard]] ImpedanceCommand impedance_wrench(const geometry::Posed& X_WB, const geometry::Twistd& V_B,
                                                const geometry::Posed& X_WD, const geometry::Twistd& V_D,
                                                const ImpedanceGains& gains);

}  // namespace vbic::control
