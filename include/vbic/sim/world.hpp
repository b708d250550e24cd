#pragma once
/// \file
/// The simulated world (ODE): one multirotor with its rigid tool, and textured targets it can
/// touch. Fixed step (1 kHz default), deterministic: the same calls give the same states.
///
/// The plant. The vehicle is one rigid body (mass and inertia from the description, centre of
/// mass at B's origin). Each rotor's thrust follows its command through a first-order lag
/// (time constant from the description, discretised exactly), clamped to the thrust limits;
/// the rotors push with the wrench M λ (robot::wrench_map). Optional linear body drag and wind
/// gusts (an Ornstein–Uhlenbeck force, seeded) act at the centre of mass. Rotor gyroscopic
/// effects and blade flapping are not modelled.
///
/// The build and its description. WorldParams::plant says how the simulated build differs
/// from the description (plant_deviation.hpp: mass, inertia, centre of mass, each rotor's
/// placement, thrust, drag and lag, idle thrust, top speed and slew); the world flies the
/// deviated build, while robot() stays the description, the model the controller is given.
/// Poses and twists are B's (the frame the description, the markers, the camera and the tool
/// are fixed to), wherever the true centre of mass sits. The default is the description itself.
///
/// Contact. Only the tool tip (a sphere, robot::RigidTool) collides, against the targets'
/// triangle meshes, as a spring–damper with Coulomb friction in physical units (contact_model.hpp).
/// The deepest contact per step is kept, so the stiffness does not add up over a mesh's
/// duplicate edge contacts. Targets are kinematic: they stay where they are put, or move with
/// a commanded twist (a surface pulled away, an active environment).
///
/// Thread-safety: a World is used from one thread at a time; separate Worlds may run in
/// separate threads.

#include "vbic/geometry/se3.hpp"
#include "vbic/io/triangle_mesh.hpp"
#include "vbic/robot/multirotor.hpp"
#include "vbic/sim/body_state.hpp"
#include "vbic/sim/contact_model.hpp"
#include "vbic/sim/plant_deviation.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>

namespace vbic::sim {

struct WindParams {
  Eigen::Vector3d mean_force_W = Eigen::Vector3d::Zero();  ///< N
  double gust_force_std_N = 0.0;       ///< stationary standard deviation per axis; 0: no gusts
  double gust_time_constant_s = 1.0;   ///< correlation time of the gusts
  std::uint64_t seed = 1;
};

struct WorldParams {
  double step_s = 1.0e-3;
  double gravity_mps2 = 9.81;
  ContactParameters contact;
  double linear_drag_N_s_per_m = 0.0;  ///< body drag force −d v_W at the centre of mass
  WindParams wind;
  /// How the simulated build differs from the description (default: not at all). Checked
  /// against the description by World's constructor.
  PlantDeviation plant;

  /// Throws std::invalid_argument naming the first bad value (forces are bounded by 1e6 N).
  void validate() const;
};

/// What a force/torque sensor between tool and tip would read: the wrench the target exerts
/// on the tool, about E, in E's axes (angular first), plus the contact's geometry in W.
struct ContactReading {
  bool in_contact = false;
  int target = -1;                                         ///< index from add_target()
  geometry::Wrenchd W_E = geometry::Wrenchd::Zero();
  Eigen::Vector3d f_W = Eigen::Vector3d::Zero();           ///< the force on the tool, in W
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();           ///< contact point
  Eigen::Vector3d n_W = Eigen::Vector3d::Zero();           ///< unit surface normal, pointing to the tool
  double penetration_m = 0.0;
};

class World {
 public:
  /// Throws std::invalid_argument for an invalid description or parameters, a plant deviation
  /// PlantDeviation::validate rejects for it, or a drag so strong that one step reverses the
  /// velocity (linear_drag_N_s_per_m · step_s >= the true mass).
  ///
  /// The simulable range: positions within ±1e6 m (geometry::kMaxCoordinate_m), |v| <= 1e4 m/s,
  /// |ω| <= 1e4 rad/s, forces and torques from outside at most 1e6 N (N·m) per axis. Arguments
  /// beyond it are rejected with std::invalid_argument.
  explicit World(const robot::MultirotorDescription& robot, const WorldParams& params = {});
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Adds a target mesh (metres, its own frame T) at X_WT; returns its index. An open mesh (one
  /// with a boundary edge: a panel, a scan) is solid from both sides, whichever way its faces
  /// wind; a closed one from outside, where its faces point (io/mesh_orientation.hpp). Throws
  /// std::invalid_argument for an invalid mesh (io::TriangleMesh::validate) or a pose that is not
  /// a finite rigid motion within the simulable range.
  int add_target(const io::TriangleMesh& mesh, const geometry::Posed& X_WT);
  /// Moves target `index` to X_WT with twist V_T (relative to W, in T) from now on: it keeps
  /// moving with V_T until told otherwise. Throws std::invalid_argument for a bad index or input
  /// that is not finite or beyond the simulable range.
  void set_target_motion(int index, const geometry::Posed& X_WT, const geometry::Twistd& V_T = geometry::Twistd::Zero());
  [[nodiscard]] geometry::Posed target_pose(int index) const;
  [[nodiscard]] int target_count() const;

  /// Puts the vehicle at `state` with its motors already spinning at `thrusts_N` (clamped).
  /// Throws std::invalid_argument for a state that is not finite or beyond the simulable range,
  /// or thrusts as command_thrusts() does.
  void reset_robot(const BodyState& state, const Eigen::VectorXd& thrusts_N);
  /// Rotor thrust commands (N), clamped to the limits (the description's, or the plant's idle
  /// thrust and top speed); the motors follow with their lag and slew.
  /// Throws for a wrong size or non-finite values.
  void command_thrusts(const Eigen::VectorXd& thrusts_N);
  /// An extra wrench on the body (in W, about the centre of mass), e.g. a test disturbance.
  /// Throws std::invalid_argument unless finite and at most 1e6 N (N·m) per axis.
  void set_disturbance_W(const geometry::Wrenchd& W_W);

  /// Advances one fixed step. Throws std::runtime_error, leaving the world as it was, when the
  /// vehicle has left the simulable range (the simulation diverged).
  void step();

  [[nodiscard]] double time_s() const;
  [[nodiscard]] double step_s() const;
  [[nodiscard]] BodyState body_state() const;
  /// The motors' states λ in commanded newtons (the thrust the controller would get for them;
  /// the true thrust is each rotor's thrust_scale times this: the same for the exact plant).
  [[nodiscard]] const Eigen::VectorXd& rotor_thrusts_N() const;
  /// M_true λ applied in the last step: about the true centre of mass, in B's axes.
  [[nodiscard]] geometry::Wrenchd rotor_wrench_B() const;
  [[nodiscard]] const ContactReading& contact() const;           ///< from the last step
  /// The description: the model the controller keeps, not the build that flies.
  [[nodiscard]] const robot::MultirotorDescription& robot() const;
  /// How the build flown differs from robot() (WorldParams::plant), and its true mass (kg),
  /// inertia about its true centre of mass (kg·m², in B) and body-wrench map (true_wrench_map).
  [[nodiscard]] const PlantDeviation& plant() const;
  [[nodiscard]] double true_mass_kg() const;
  [[nodiscard]] const Eigen::Matrix3d& true_inertia_B() const;
  [[nodiscard]] const Eigen::Matrix<double, 6, Eigen::Dynamic>& true_wrench_map() const;
  /// Kinetic energy of the vehicle (J) and its potential energy m g z (J), of the true build
  /// (its mass, inertia and centre of mass).
  [[nodiscard]] double kinetic_energy_J() const;
  [[nodiscard]] double potential_energy_J() const;
  /// Work (J) the environment has done on the vehicle since the start: the contact at the tool,
  /// wind, drag and disturbances (not the rotors, not gravity), integrated with the midpoint
  /// velocities of each step. Negative where the target takes energy (friction, its damping).
  [[nodiscard]] double environment_work_J() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vbic::sim
