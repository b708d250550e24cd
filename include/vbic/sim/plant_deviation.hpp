#pragma once
/// \file
/// How the simulated vehicle differs from its description, the model the controller keeps
/// (issue 19 §1). The world is told the description (robot::MultirotorDescription: what the
/// vehicle was designed and calibrated as) and a PlantDeviation; it flies the deviated build,
/// while World::robot() stays the description, which is all the robot's code is given.
///
/// The deviated build (docs/simulator.md, "The plant and the model"):
/// - rigid body: mass m·mass_scale; principal moments J_ii·inertia_scale_i about the true
///   centre of mass, which sits at com_offset_B in B (B keeps its origin: the motion capture's
///   markers, the camera, the tool and the rotors are fixed to B, not to the centre of mass);
/// - rotor i: hub at p_BR + p_offset_B, thrust axis exp([tilt_B]×) n_B, thrust
///   thrust_scale · λ_i for a motor state λ_i in the newtons the controller commands (the ESC
///   turns a command into a speed with the described k_f; the true k_f differs), reaction torque
///   drag_scale · c per newton of true thrust, motor time constant τ·time_constant_scale;
/// - rotor dynamics: each motor state follows its command through its first-order lag, at most
///   max_thrust_rate_N_per_s (slew), between idle_thrust_N (the armed motors never stop) and
///   max_thrust_N (top speed); 0: the description's min_thrust_N / max_thrust_N, no slew limit.
///
/// Every field at its default is the description itself, simulated exactly as before.
/// PlantTolerances and draw_plant_deviation() draw a deviation from a seed within bounds.

#include "vbic/robot/multirotor.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace vbic::sim {

/// One rotor's build against its description.
struct RotorDeviation {
  Eigen::Vector3d p_offset_B = Eigen::Vector3d::Zero();  ///< hub displaced by this, in B (m)
  Eigen::Vector3d tilt_B = Eigen::Vector3d::Zero();      ///< thrust axis turned by this rotation vector (rad)
  double thrust_scale = 1.0;         ///< true thrust per commanded newton (k_f,true / k_f)
  double drag_scale = 1.0;           ///< true reaction torque per newton of thrust, over drag_to_thrust_m
  double time_constant_scale = 1.0;  ///< true motor time constant over motor_time_constant_s
};

struct PlantDeviation {
  double mass_scale = 1.0;
  Eigen::Vector3d inertia_scale = Eigen::Vector3d::Ones();  ///< per diagonal element of inertia_B
  Eigen::Vector3d com_offset_B = Eigen::Vector3d::Zero();   ///< the true centre of mass in B (m)
  std::vector<RotorDeviation> rotors;  ///< empty: every rotor as described; else one per rotor
  double idle_thrust_N = 0.0;            ///< lowest motor state while flying (0: the description's min_thrust_N)
  double max_thrust_N = 0.0;             ///< top speed as a motor state (0: the description's max_thrust_N)
  double max_thrust_rate_N_per_s = 0.0;  ///< slew limit of each motor state (0: none)

  /// True when every field is at its default: the description, simulated exactly.
  [[nodiscard]] bool exact() const;
  /// Throws std::invalid_argument naming the first bad field (expected vs got): scales outside
  /// [0.5, 2], an offset beyond 0.1 m, a tilt beyond 10°, a rotor list of the wrong size, limits
  /// that are negative, not finite, or leave no room (idle above top speed).
  void validate(const robot::MultirotorDescription& robot) const;
};

/// The bounds a deviation is drawn within (all 0: the exact plant). Relative errors are
/// fractions: mass 0.05 draws mass_scale uniformly in [0.95, 1.05].
struct PlantTolerances {
  double mass = 0.0;                 ///< relative, [0, 0.5]
  double inertia = 0.0;              ///< relative, each principal moment on its own, [0, 0.5]
  double com_offset_m = 0.0;         ///< the centre of mass uniform in a ball of this radius, [0, 0.1] m
  double rotor_tilt_deg = 0.0;       ///< each thrust axis turned by up to this, about a random axis ⊥ to it, [0, 10]
  double rotor_position_m = 0.0;     ///< each hub uniform in a ball of this radius, [0, 0.1] m
  double thrust_coefficient = 0.0;   ///< relative, per rotor, [0, 0.5]
  double drag_coefficient = 0.0;     ///< relative, per rotor, [0, 0.5]
  double motor_time_constant = 0.0;  ///< relative, per rotor, [0, 0.5]
  // The rotor dynamics are properties of the build, not drawn: copied into the deviation.
  double idle_thrust_N = 0.0;
  double max_thrust_N = 0.0;
  double max_thrust_rate_N_per_s = 0.0;

  /// True when nothing is drawn and no limit is set.
  [[nodiscard]] bool exact() const;
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

/// Draws a deviation of `robot` from `seed` (its own generator: the same tolerances, vehicle
/// and seed give the same deviation, and each quantity keeps its draw when another tolerance
/// changes). A tolerance of 0 leaves its field exactly at the default, so all-0 tolerances give
/// PlantDeviation{} (exact() is true). Throws std::invalid_argument for invalid tolerances or
/// an invalid description.
[[nodiscard]] PlantDeviation draw_plant_deviation(const PlantTolerances& tolerances,
                                                  const robot::MultirotorDescription& robot, std::uint64_t seed);

/// The body-wrench map of the deviated build (6 × rotors, as robot::wrench_map): the wrench
/// about the true centre of mass, in B's axes, angular part first, is M_true λ for motor states
/// λ (commanded newtons; the thrust scales are in its columns). For an exact deviation it is
/// robot::wrench_map(robot). Throws std::invalid_argument as PlantDeviation::validate.
[[nodiscard]] Eigen::Matrix<double, 6, Eigen::Dynamic> true_wrench_map(const robot::MultirotorDescription& robot,
                                                                        const PlantDeviation& deviation);

}  // namespace vbic::sim
