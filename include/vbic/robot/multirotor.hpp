#pragma once
/// \file
/// Description of a multirotor: mass, inertia and rotor layout, the one source the simulator
/// and the controller both read. Body frame B: origin at the centre of mass, z up through the
/// hub, x along the bisector of the first two arms' gap (REP-103: x forward, z up), metres.

#include "vbic/robot/rigid_tool.hpp"

#include <Eigen/Core>

#include <vector>

namespace vbic::robot {

/// One rotor: where it is, where it pushes, which way it spins.
struct Rotor {
  Eigen::Vector3d p_BR = Eigen::Vector3d::Zero();    ///< rotor hub in B (m)
  Eigen::Vector3d n_B = Eigen::Vector3d::UnitZ();    ///< unit thrust direction in B
  int spin = 1;  ///< +1: turns counter-clockwise about n_B (reaction torque along −n_B); −1: clockwise
};

struct MultirotorDescription {
  double mass_kg = 0;
  Eigen::Matrix3d inertia_B = Eigen::Matrix3d::Zero();  ///< about the centre of mass, in B (kg·m²)
  std::vector<Rotor> rotors;
  double drag_to_thrust_m = 0;        ///< c = k_m / k_f: reaction torque per newton of thrust (m)
  double thrust_coefficient = 0;      ///< k_f: thrust = k_f ω² (N·s²/rad²)
  double min_thrust_N = 0;            ///< per rotor
  double max_thrust_N = 0;            ///< per rotor
  double motor_time_constant_s = 0;   ///< first-order motor (thrust) response
  RigidTool tool;                     ///< the boom and its tip (its mass is part of mass_kg)

  /// Throws std::invalid_argument naming the first bad field (expected vs got).
  void validate() const;
};

/// A hexarotor with tilted rotors, as the paper's platform (Sec. IV-A): six arms 60° apart
/// starting at `first_arm_deg`, each rotor tilted by ±`tilt_deg` about its arm (alternating),
/// spins alternating. Defaults: the public RotorS model of the authors' platform
/// (shared/docs/equations.md) with a battery, 0.68 m hub to hub.
struct TiltedHexarotorParams {
  double arm_length_m = 0.34;
  double tilt_deg = 47.0;
  double first_arm_deg = 30.0;
  double mass_kg = 2.5;
  Eigen::Vector3d inertia_diag_kg_m2 = Eigen::Vector3d(0.05097, 0.05027, 0.09434);
  double drag_to_thrust_m = 0.0135;
  double thrust_coefficient = 2.031e-5;
  double max_thrust_N = 12.5;
  double motor_time_constant_s = 0.0182;
  double tool_length_m = 0.55;        ///< boom from the centre of mass to the tip, along +x_B
  double tool_tip_radius_m = 0.005;
};
/// Throws std::invalid_argument naming the first bad field (here, or in the description it makes).
[[nodiscard]] MultirotorDescription make_tilted_hexarotor(const TiltedHexarotorParams& params = {});

/// Body-wrench map M (6 × rotors): the wrench on B, about its origin and in B's axes, angular
/// part first, is W_B = M λ for rotor thrusts λ (N). Column i = [p_i × n_i − spin_i c n_i; n_i].
/// Throws std::invalid_argument for an invalid description (MultirotorDescription::validate).
[[nodiscard]] Eigen::Matrix<double, 6, Eigen::Dynamic> wrench_map(const MultirotorDescription& robot);

}  // namespace vbic::robot
