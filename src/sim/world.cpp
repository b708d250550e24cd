#include "vbic/sim/world.hpp"

#include "world_impl.hpp"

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

using namespace detail;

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
