#pragma once
// The simulated world's state behind World (private to src/sim): the ODE world, the vehicle's
// body and tool tip, the targets, and what the step and the contact (world_contact.cpp) share.
#include "vbic/sim/world.hpp"

#include <ode/ode.h>

#include <Eigen/Geometry>

#include <random>
#include <vector>

namespace vbic::sim::detail {

inline Eigen::Vector3d to_eigen(const dReal* v) { return {v[0], v[1], v[2]}; }

inline Eigen::Matrix3d rotation_of(dBodyID body) {
  const dReal* q = dBodyGetQuaternion(body);  // (w, x, y, z)
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}

inline Eigen::Vector3d velocity_of_point(dBodyID body, const Eigen::Vector3d& p_W) {
  dVector3 v;
  dBodyGetPointVel(body, p_W.x(), p_W.y(), p_W.z(), v);
  return to_eigen(v);
}

struct Target {
  dBodyID body = nullptr;  // kinematic: its pose and twist are set, never integrated from forces
  dGeomID geom = nullptr;
  dTriMeshDataID data = nullptr;
  // ODE's sphere–mesh contact is one-sided: a triangle whose plane has the sphere's centre behind
  // it gives no contact. An open surface is solid from both sides through a second mesh of the
  // same triangles wound the other way; closed ones have an inside nothing comes from.
  dGeomID back_geom = nullptr;
  dTriMeshDataID back_data = nullptr;
  std::vector<double> vertices;    // ODE keeps pointers into these
  std::vector<dTriIndex> indices, back_indices;
};

}  // namespace vbic::sim::detail

namespace vbic::sim {

struct World::Impl {
  robot::MultirotorDescription robot;
  WorldParams params;
  Eigen::Matrix<double, 6, Eigen::Dynamic> M;
  SoftConstraint softness;
  Eigen::VectorXd motor_blend;  // per rotor, exact first-order step: 1 − exp(−h/τ)
  // The build flown (WorldParams::plant): its mass, inertia about its centre of mass C, C in B
  // (the ODE body is C, with B's axes), the motors' limits and slew per step, the thrust scales.
  bool exact = true;
  double mass_kg = 0;
  Eigen::Matrix3d inertia_B = Eigen::Matrix3d::Zero();
  Eigen::Vector3d p_BC = Eigen::Vector3d::Zero();
  double min_state_N = 0, max_state_N = 0, max_step_N = 0;

  dWorldID world = nullptr;
  dBodyID body = nullptr;
  dGeomID tip = nullptr;
  dJointGroupID contact_joints = nullptr;
  dJointFeedback feedback{};
  std::vector<detail::Target> targets;

  Eigen::VectorXd thrusts, commands;
  geometry::Wrenchd rotor_wrench = geometry::Wrenchd::Zero();
  geometry::Wrenchd disturbance_W = geometry::Wrenchd::Zero();
  Eigen::Vector3d gust_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d external_force_W = Eigen::Vector3d::Zero();  // wind, drag, disturbance: this step's
  double environment_work_J = 0;
  std::mt19937_64 rng;
  std::normal_distribution<double> normal{0.0, 1.0};
  ContactReading contact;
  long steps = 0;

  ~Impl() {
    for (detail::Target& t : targets) {
      dGeomDestroy(t.geom);
      dGeomTriMeshDataDestroy(t.data);
      if (t.back_geom) dGeomDestroy(t.back_geom);
      if (t.back_data) dGeomTriMeshDataDestroy(t.back_data);
    }
    if (tip) dGeomDestroy(tip);
    if (contact_joints) dJointGroupDestroy(contact_joints);
    if (world) dWorldDestroy(world);  // destroys the bodies too
  }

  // B's pose and twist from the ODE body's (C's), and back.
  [[nodiscard]] geometry::Posed X_WB() const;
  void set_pose_B(const geometry::Posed& X_WB);
  void set_twist_B(const geometry::Twistd& V_B);
  void apply_forces();
  void make_contact();
  [[nodiscard]] Eigen::Vector3d predicted_slip(const Eigen::Vector3d& p_W, const Eigen::Vector3d& n_W, dBodyID target_body) const;
};

}  // namespace vbic::sim
