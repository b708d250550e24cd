#include "vbic/sim/world.hpp"

#include "vbic/geometry/point_cloud.hpp"
#include "vbic/io/mesh_orientation.hpp"

#include <ode/ode.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <cmath>
#include <mutex>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace vbic::sim {
namespace {

// The simulable range: positions within the coordinate bound, speeds and forces far beyond any
// vehicle's and far below where ODE's arithmetic overflows (it aborts near |ω| = 1e154 rad/s).
constexpr double kMaxPosition_m = geometry::kMaxCoordinate_m;
constexpr double kMaxSpeed_mps = 1e4;
constexpr double kMaxAngularSpeed_radps = 1e4;
constexpr double kMaxForce_N = 1e6;  // and N·m, for disturbances and wind

void init_ode_once() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  // Collision scratch memory is per thread; the call is cheap when it is already there.
  dAllocateODEDataForThread(dAllocateMaskAll);
}

Eigen::Vector3d to_eigen(const dReal* v) { return {v[0], v[1], v[2]}; }

Eigen::Matrix3d rotation_of(dBodyID body) {
  const dReal* q = dBodyGetQuaternion(body);  // (w, x, y, z)
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}

void set_body_pose(dBodyID body, const geometry::Posed& X_WA) {
  const Eigen::Quaterniond q(X_WA.linear());
  const dQuaternion dq = {q.w(), q.x(), q.y(), q.z()};
  dBodySetPosition(body, X_WA.translation().x(), X_WA.translation().y(), X_WA.translation().z());
  dBodySetQuaternion(body, dq);
}

void set_body_twist(dBodyID body, const geometry::Twistd& V_A) {
  const Eigen::Matrix3d R_WA = rotation_of(body);
  const Eigen::Vector3d w_W = R_WA * V_A.head<3>();
  const Eigen::Vector3d v_W = R_WA * V_A.tail<3>();
  dBodySetAngularVel(body, w_W.x(), w_W.y(), w_W.z());
  dBodySetLinearVel(body, v_W.x(), v_W.y(), v_W.z());
}

Eigen::Vector3d velocity_of_point(dBodyID body, const Eigen::Vector3d& p_W) {
  dVector3 v;
  dBodyGetPointVel(body, p_W.x(), p_W.y(), p_W.z(), v);
  return to_eigen(v);
}

void require_pose(const geometry::Posed& X, const char* what) {
  if (!X.matrix().allFinite() || !geometry::is_rotation(Eigen::Matrix3d(X.linear()))) {
    throw std::invalid_argument(std::string("World: ") + what + " must be a finite rigid motion");
  }
  if (X.translation().cwiseAbs().maxCoeff() > kMaxPosition_m) {
    throw std::invalid_argument(std::string("World: ") + what + " is beyond ±1e6 m (geometry::kMaxCoordinate_m)");
  }
}

// A twist within the simulable range: finite, |ω| <= kMaxAngularSpeed_radps, |v| <= kMaxSpeed_mps.
bool twist_in_range(const geometry::Twistd& V) {
  return V.allFinite() && V.head<3>().norm() <= kMaxAngularSpeed_radps && V.tail<3>().norm() <= kMaxSpeed_mps;
}

void require_twist(const geometry::Twistd& V, const char* who, const char* what) {
  if (!twist_in_range(V)) {
    throw std::invalid_argument(std::string(who) + ": " + what + " must be finite, with |ω| <= 1e4 rad/s and " +
                                "|v| <= 1e4 m/s (the simulable range)");
  }
}

bool wrench_in_range(const geometry::Wrenchd& W) { return W.allFinite() && W.cwiseAbs().maxCoeff() <= kMaxForce_N; }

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

}  // namespace

void WorldParams::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("WorldParams: " + what); };
  if (!(std::isfinite(step_s) && step_s > 0 && step_s <= 0.01)) fail("step_s must be in (0, 0.01] s");
  if (!(std::isfinite(gravity_mps2) && gravity_mps2 >= 0)) fail("gravity_mps2 must be finite and >= 0");
  contact.validate();
  if (!(std::isfinite(linear_drag_N_s_per_m) && linear_drag_N_s_per_m >= 0)) fail("linear_drag_N_s_per_m must be >= 0");
  if (!wind.mean_force_W.allFinite() || wind.mean_force_W.cwiseAbs().maxCoeff() > kMaxForce_N) {
    fail("wind.mean_force_W must be finite, at most 1e6 N per axis");
  }
  if (!(std::isfinite(wind.gust_force_std_N) && wind.gust_force_std_N >= 0 && wind.gust_force_std_N <= kMaxForce_N)) {
    fail("wind.gust_force_std_N must be in [0, 1e6] N");
  }
  if (!(std::isfinite(wind.gust_time_constant_s) && wind.gust_time_constant_s > 0)) {
    fail("wind.gust_time_constant_s must be > 0");
  }
}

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
  std::vector<Target> targets;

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
    for (Target& t : targets) {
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
  void read_contact(const dContactGeom& geom, int target_index);
};

World::World(const robot::MultirotorDescription& robot, const WorldParams& params) : impl_(std::make_unique<Impl>()) {
  robot.validate();
  params.validate();
  // The drag is a force from the velocity at the start of the step: beyond d h = m it reverses
  // the velocity within one step, and the step after grows it (a numerical blow-up, not drag).
  params.plant.validate(robot);
  const PlantDeviation& plant = params.plant;
  const double mass_kg = plant.exact() ? robot.mass_kg : robot.mass_kg * plant.mass_scale;
  if (!(params.linear_drag_N_s_per_m * params.step_s < mass_kg)) {
    throw std::invalid_argument("WorldParams: linear_drag_N_s_per_m " + std::to_string(params.linear_drag_N_s_per_m) +
                                " times step_s " + std::to_string(params.step_s) + " must stay below the mass " +
                                std::to_string(mass_kg) + " kg (the step would reverse the velocity)");
  }
  init_ode_once();
  Impl& s = *impl_;
  s.robot = robot;
  s.params = params;
  s.exact = plant.exact();
  s.mass_kg = mass_kg;
  s.inertia_B = robot.inertia_B;
  s.min_state_N = robot.min_thrust_N;
  s.max_state_N = robot.max_thrust_N;
  const auto n = static_cast<Eigen::Index>(robot.rotors.size());
  s.motor_blend = Eigen::VectorXd::Ones(n);
  if (s.exact) {
    s.M = robot::wrench_map(robot);
    if (robot.motor_time_constant_s > 0) {
      s.motor_blend.setConstant(1.0 - std::exp(-params.step_s / robot.motor_time_constant_s));
    }
  } else {
    // J_true = S^½ J S^½: each principal moment scaled, the matrix still positive definite.
    const Eigen::Vector3d root = plant.inertia_scale.cwiseSqrt();
    s.inertia_B = root.asDiagonal() * robot.inertia_B * root.asDiagonal();
    s.p_BC = plant.com_offset_B;
    s.M = sim::true_wrench_map(robot, plant);
    s.min_state_N = std::max(robot.min_thrust_N, plant.idle_thrust_N);
    if (plant.max_thrust_N > 0) s.max_state_N = std::min(robot.max_thrust_N, plant.max_thrust_N);
    s.max_step_N = plant.max_thrust_rate_N_per_s * params.step_s;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double scale = plant.rotors.empty() ? 1.0 : plant.rotors[static_cast<std::size_t>(i)].time_constant_scale;
      const double tau = robot.motor_time_constant_s * scale;
      if (tau > 0) s.motor_blend[i] = 1.0 - std::exp(-params.step_s / tau);
    }
  }
  s.softness = soft_constraint(params.contact, params.step_s);
  s.rng.seed(params.wind.seed);

  s.world = dWorldCreate();
  dWorldSetGravity(s.world, 0, 0, -params.gravity_mps2);
  s.contact_joints = dJointGroupCreate(0);
  s.body = dBodyCreate(s.world);
  dMass mass;
  const Eigen::Matrix3d& J = s.inertia_B;
  dMassSetParameters(&mass, s.mass_kg, 0, 0, 0, J(0, 0), J(1, 1), J(2, 2), J(0, 1), J(0, 2), J(1, 2));
  dBodySetMass(s.body, &mass);
  dBodySetFiniteRotationMode(s.body, 1);  // exact exp(ω h) orientation update
  s.tip = dCreateSphere(nullptr, robot.tool.tip_radius_m);
  dGeomSetBody(s.tip, s.body);
  const Eigen::Vector3d c = s.exact ? robot.tool.p_B_tip_centre() : Eigen::Vector3d(robot.tool.p_B_tip_centre() - s.p_BC);
  dGeomSetOffsetPosition(s.tip, c.x(), c.y(), c.z());

  s.thrusts = Eigen::VectorXd::Zero(n);
  s.commands = Eigen::VectorXd::Zero(n);
}

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

int World::add_target(const io::TriangleMesh& mesh, const geometry::Posed& X_WT) {
  mesh.validate();
  require_pose(X_WT, "X_WT");
  Impl& s = *impl_;
  Target t;
  t.vertices.reserve(mesh.positions.size() * 3);
  for (const Eigen::Vector3f& p : mesh.positions) t.vertices.insert(t.vertices.end(), {p.x(), p.y(), p.z()});
  t.indices.reserve(mesh.triangles.size() * 3);
  for (const Eigen::Vector3i& f : mesh.triangles) {
    t.indices.insert(t.indices.end(), {static_cast<dTriIndex>(f[0]), static_cast<dTriIndex>(f[1]), static_cast<dTriIndex>(f[2])});
  }
  t.data = dGeomTriMeshDataCreate();
  dGeomTriMeshDataBuildDouble(t.data, t.vertices.data(), 3 * sizeof(double), static_cast<int>(mesh.positions.size()),
                              t.indices.data(), static_cast<int>(t.indices.size()), 3 * sizeof(dTriIndex));
  t.geom = dCreateTriMesh(nullptr, t.data, nullptr, nullptr, nullptr);
  t.body = dBodyCreate(s.world);
  dBodySetKinematic(t.body);
  dGeomSetBody(t.geom, t.body);
  if (!io::analyse_orientation(mesh).closed()) {
    t.back_indices.reserve(t.indices.size());
    for (const Eigen::Vector3i& f : mesh.triangles) {
      t.back_indices.insert(t.back_indices.end(),
                            {static_cast<dTriIndex>(f[0]), static_cast<dTriIndex>(f[2]), static_cast<dTriIndex>(f[1])});
    }
    t.back_data = dGeomTriMeshDataCreate();
    dGeomTriMeshDataBuildDouble(t.back_data, t.vertices.data(), 3 * sizeof(double),
                                static_cast<int>(mesh.positions.size()), t.back_indices.data(),
                                static_cast<int>(t.back_indices.size()), 3 * sizeof(dTriIndex));
    t.back_geom = dCreateTriMesh(nullptr, t.back_data, nullptr, nullptr, nullptr);
    dGeomSetBody(t.back_geom, t.body);
  }
  set_body_pose(t.body, X_WT);
  s.targets.push_back(std::move(t));
  return static_cast<int>(s.targets.size()) - 1;
}

void World::set_target_motion(int index, const geometry::Posed& X_WT, const geometry::Twistd& V_T) {
  if (index < 0 || index >= target_count()) {
    throw std::invalid_argument("World::set_target_motion: no target " + std::to_string(index) + " (have " +
                                std::to_string(target_count()) + ")");
  }
  require_pose(X_WT, "X_WT");
  require_twist(V_T, "World::set_target_motion", "V_T");
  dBodyID body = impl_->targets[static_cast<std::size_t>(index)].body;
  set_body_pose(body, X_WT);
  set_body_twist(body, V_T);
}

geometry::Posed World::target_pose(int index) const {
  if (index < 0 || index >= target_count()) throw std::invalid_argument("World::target_pose: bad index");
  dBodyID body = impl_->targets[static_cast<std::size_t>(index)].body;
  return geometry::make_pose(rotation_of(body), to_eigen(dBodyGetPosition(body)));
}

int World::target_count() const { return static_cast<int>(impl_->targets.size()); }

void World::reset_robot(const BodyState& state, const Eigen::VectorXd& thrusts_N) {
  require_pose(state.X_WB, "state.X_WB");
  require_twist(state.V_B, "World::reset_robot", "state.V_B");
  command_thrusts(thrusts_N);
  Impl& s = *impl_;
  s.thrusts = s.commands;
  s.set_pose_B(state.X_WB);
  s.set_twist_B(state.V_B);
  dBodySetForce(s.body, 0, 0, 0);
  dBodySetTorque(s.body, 0, 0, 0);
}

void World::command_thrusts(const Eigen::VectorXd& thrusts_N) {
  Impl& s = *impl_;
  if (thrusts_N.size() != s.commands.size()) {
    throw std::invalid_argument("World::command_thrusts: expected " + std::to_string(s.commands.size()) +
                                " thrusts, got " + std::to_string(thrusts_N.size()));
  }
  if (!thrusts_N.allFinite()) throw std::invalid_argument("World::command_thrusts: thrusts must be finite");
  s.commands = thrusts_N.cwiseMax(s.min_state_N).cwiseMin(s.max_state_N);
}

void World::set_disturbance_W(const geometry::Wrenchd& W_W) {
  if (!wrench_in_range(W_W)) {
    throw std::invalid_argument("World::set_disturbance_W: wrench must be finite, at most 1e6 N and N·m per axis");
  }
  impl_->disturbance_W = W_W;
}

geometry::Posed World::Impl::X_WB() const {
  const Eigen::Matrix3d R_WB = rotation_of(body);
  const Eigen::Vector3d p_WC = to_eigen(dBodyGetPosition(body));
  return geometry::make_pose(R_WB, exact ? p_WC : Eigen::Vector3d(p_WC - R_WB * p_BC));
}

void World::Impl::set_pose_B(const geometry::Posed& X_WB) {
  if (exact) return set_body_pose(body, X_WB);
  geometry::Posed X_WC = X_WB;
  X_WC.translation() += X_WB.linear() * p_BC;
  set_body_pose(body, X_WC);
}

void World::Impl::set_twist_B(const geometry::Twistd& V_B) {
  if (exact) return set_body_twist(body, V_B);
  geometry::Twistd V_C = V_B;  // C moves with v_B + ω × p_BC, in the same axes
  V_C.tail<3>() += V_B.head<3>().cross(p_BC);
  set_body_twist(body, V_C);
}

void World::Impl::apply_forces() {
  rotor_wrench = M * thrusts;  // eq.: W_B = M λ, about the centre of mass, in B
  dBodyAddRelTorque(body, rotor_wrench[0], rotor_wrench[1], rotor_wrench[2]);
  dBodyAddRelForce(body, rotor_wrench[3], rotor_wrench[4], rotor_wrench[5]);

  Eigen::Vector3d f_W = disturbance_W.tail<3>() + params.wind.mean_force_W;
  if (params.linear_drag_N_s_per_m > 0) f_W -= params.linear_drag_N_s_per_m * to_eigen(dBodyGetLinearVel(body));
  if (params.wind.gust_force_std_N > 0) {
    // Exact discretisation of an Ornstein–Uhlenbeck process with the stated stationary σ.
    const double a = std::exp(-params.step_s / params.wind.gust_time_constant_s);
    const double b = params.wind.gust_force_std_N * std::sqrt(1.0 - a * a);
    for (int i = 0; i < 3; ++i) gust_W[i] = a * gust_W[i] + b * normal(rng);
    f_W += gust_W;
  }
  dBodyAddForce(body, f_W.x(), f_W.y(), f_W.z());
  dBodyAddTorque(body, disturbance_W[0], disturbance_W[1], disturbance_W[2]);
  external_force_W = f_W;
}

// Tangential velocity of the tool's point at p_W relative to the target at the end of this
// step if there were no contact: now plus h times the point's acceleration under the forces
// accumulated so far and gravity (rigid-body kinematics, gyroscopic term included).
Eigen::Vector3d World::Impl::predicted_slip(const Eigen::Vector3d& p_W, const Eigen::Vector3d& n_W,
                                            dBodyID target_body) const {
  const Eigen::Matrix3d R_WB = rotation_of(body);
  const Eigen::Vector3d w_W = to_eigen(dBodyGetAngularVel(body));
  const Eigen::Vector3d r_W = p_W - to_eigen(dBodyGetPosition(body));
  const Eigen::Matrix3d J_W = R_WB * inertia_B * R_WB.transpose();
  const Eigen::Vector3d a_com =
      to_eigen(dBodyGetForce(body)) / mass_kg - Eigen::Vector3d(0, 0, params.gravity_mps2);
  const Eigen::Vector3d alpha_W = J_W.ldlt().solve(to_eigen(dBodyGetTorque(body)) - w_W.cross(J_W * w_W));
  const Eigen::Vector3d a_point = a_com + alpha_W.cross(r_W) + w_W.cross(w_W.cross(r_W));
  const Eigen::Vector3d v_rel =
      velocity_of_point(body, p_W) + params.step_s * a_point - velocity_of_point(target_body, p_W);
  return v_rel - v_rel.dot(n_W) * n_W;
}

void World::Impl::make_contact() {
  contact = ContactReading{};
  dContactGeom deepest{};
  int deepest_target = -1;
  constexpr int kMaxContacts = 16;
  dContactGeom found[kMaxContacts];
  for (std::size_t i = 0; i < targets.size(); ++i) {
    // The front first, so that it wins a tie: a tip in front of a surface is pushed out to the
    // front. From behind only the back mesh finds the tip (ODE skips triangles it is behind),
    // and in front the back mesh's contacts (triangles near a crease the centre is behind) are
    // no deeper than the front's, since the front triangle under the tip is the nearest.
    for (dGeomID geom : {targets[i].geom, targets[i].back_geom}) {
      if (!geom) continue;
      const int n = dCollide(tip, geom, kMaxContacts, found, sizeof(dContactGeom));
      for (int k = 0; k < n; ++k) {
        if (deepest_target < 0 || found[k].depth > deepest.depth) {
          deepest = found[k];
          deepest_target = static_cast<int>(i);
        }
      }
    }
  }
  if (deepest_target < 0) return;
  dBodyID target_body = targets[static_cast<std::size_t>(deepest_target)].body;
  const Eigen::Vector3d p_W = to_eigen(deepest.pos);
  const Eigen::Vector3d n_W = to_eigen(deepest.normal);
  const Eigen::Vector3d v_slip = predicted_slip(p_W, n_W, target_body);

  dContact c{};
  c.geom = deepest;
  c.surface.mode = dContactSoftERP | dContactSoftCFM | dContactApprox1;
  c.surface.mu = params.contact.friction_coefficient;
  c.surface.soft_erp = softness.erp;
  c.surface.soft_cfm = softness.cfm;
  // ODE's friction is a pyramid; with its first axis against the slip the tool would have
  // without friction, the bound is μ N along the slip whatever its direction (a cone-like law),
  // and a stuck tool starts to slide in the direction it is pushed.
  if (v_slip.norm() > 1e-12) {
    const Eigen::Vector3d dir = -v_slip.normalized();
    c.surface.mode |= dContactFDir1;
    c.fdir1[0] = dir.x();
    c.fdir1[1] = dir.y();
    c.fdir1[2] = dir.z();
  }
  dJointID joint = dJointCreateContact(world, contact_joints, &c);
  dJointAttach(joint, body, target_body);
  dJointSetFeedback(joint, &feedback);
  contact.in_contact = true;
  contact.target = deepest_target;
  contact.p_W = p_W;
  contact.n_W = n_W;
  contact.penetration_m = deepest.depth;
}

void World::step() {
  init_ode_once();
  Impl& s = *impl_;
  // ODE aborts the process (an internal assertion) once the body spins so fast that its
  // quaternion update overflows; say where the state went instead, while it is still finite.
  const Eigen::Vector3d p = to_eigen(dBodyGetPosition(s.body));
  const Eigen::Vector3d v = to_eigen(dBodyGetLinearVel(s.body)), w = to_eigen(dBodyGetAngularVel(s.body));
  if (!(p.allFinite() && p.cwiseAbs().maxCoeff() <= kMaxPosition_m && v.allFinite() && v.norm() <= kMaxSpeed_mps &&
        w.allFinite() && w.norm() <= kMaxAngularSpeed_radps)) {
    throw std::runtime_error("World::step: at t = " + std::to_string(time_s()) +
                             " s the vehicle left the simulable range (|p| <= 1e6 m, |v| <= 1e4 m/s, |ω| <= 1e4 "
                             "rad/s): |p| = " + std::to_string(p.norm()) + " m, |v| = " + std::to_string(v.norm()) +
                             " m/s, |ω| = " + std::to_string(w.norm()) + " rad/s");
  }
  s.apply_forces();
  s.make_contact();
  // The environment's work this step at the midpoint velocities: with ODE's semi-implicit step
  // the kinetic energy changes by h F·(v₀ + v₁)/2, so this is the work the forces really did.
  const Eigen::Vector3d v0 = to_eigen(dBodyGetLinearVel(s.body)), w0 = to_eigen(dBodyGetAngularVel(s.body));
  const Eigen::Vector3d v_contact0 = s.contact.in_contact ? velocity_of_point(s.body, s.contact.p_W) : Eigen::Vector3d::Zero();
  dWorldStep(s.world, s.params.step_s);
  const Eigen::Vector3d v1 = to_eigen(dBodyGetLinearVel(s.body)), w1 = to_eigen(dBodyGetAngularVel(s.body));
  double work = s.external_force_W.dot(v0 + v1) + s.disturbance_W.head<3>().dot(w0 + w1);
  if (s.contact.in_contact) {
    work += to_eigen(s.feedback.f1).dot(v_contact0 + velocity_of_point(s.body, s.contact.p_W));
  }
  s.environment_work_J += 0.5 * s.params.step_s * work;
  if (s.contact.in_contact) {
    const Eigen::Vector3d f_W = to_eigen(s.feedback.f1);  // on the robot, through the contact point
    const geometry::Posed X_WE = s.X_WB() * s.robot.tool.X_BE;
    const Eigen::Matrix3d R_EW = X_WE.linear().transpose();
    s.contact.f_W = f_W;
    s.contact.W_E << R_EW * (s.contact.p_W - X_WE.translation()).cross(f_W), R_EW * f_W;
  }
  dJointGroupEmpty(s.contact_joints);
  if (s.max_step_N > 0) {  // the motors lag behind their commands, at most so fast
    s.thrusts += s.motor_blend.cwiseProduct(s.commands - s.thrusts).cwiseMax(-s.max_step_N).cwiseMin(s.max_step_N);
  } else {
    s.thrusts += s.motor_blend.cwiseProduct(s.commands - s.thrusts);
  }
  ++s.steps;
}

double World::time_s() const { return static_cast<double>(impl_->steps) * impl_->params.step_s; }
double World::step_s() const { return impl_->params.step_s; }

BodyState World::body_state() const {
  const Impl& s = *impl_;
  BodyState state;
  const Eigen::Matrix3d R_WB = rotation_of(s.body);
  state.X_WB = s.X_WB();
  state.V_B << R_WB.transpose() * to_eigen(dBodyGetAngularVel(s.body)),
      R_WB.transpose() * to_eigen(dBodyGetLinearVel(s.body));
  if (!s.exact) state.V_B.tail<3>() -= state.V_B.head<3>().cross(s.p_BC);  // B moves with v_C − ω × p_BC
  return state;
}

const Eigen::VectorXd& World::rotor_thrusts_N() const { return impl_->thrusts; }
geometry::Wrenchd World::rotor_wrench_B() const { return impl_->rotor_wrench; }
const ContactReading& World::contact() const { return impl_->contact; }
const robot::MultirotorDescription& World::robot() const { return impl_->robot; }
const PlantDeviation& World::plant() const { return impl_->params.plant; }
double World::true_mass_kg() const { return impl_->mass_kg; }
const Eigen::Matrix3d& World::true_inertia_B() const { return impl_->inertia_B; }
const Eigen::Matrix<double, 6, Eigen::Dynamic>& World::true_wrench_map() const { return impl_->M; }

double World::kinetic_energy_J() const {
  const Impl& s = *impl_;
  const Eigen::Matrix3d R_WB = rotation_of(s.body);
  const Eigen::Vector3d w = R_WB.transpose() * to_eigen(dBodyGetAngularVel(s.body));
  const Eigen::Vector3d v = R_WB.transpose() * to_eigen(dBodyGetLinearVel(s.body));  // of the centre of mass
  return 0.5 * s.mass_kg * v.squaredNorm() + 0.5 * w.dot(s.inertia_B * w);
}

double World::environment_work_J() const { return impl_->environment_work_J; }

double World::potential_energy_J() const {
  return impl_->mass_kg * impl_->params.gravity_mps2 * to_eigen(dBodyGetPosition(impl_->body)).z();
}

}  // namespace vbic::sim
