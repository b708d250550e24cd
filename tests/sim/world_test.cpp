#include "vbic/sim/world.hpp"

#include "support/test_meshes.hpp"
#include "vbic/geometry/so3.hpp"

#include <gtest/gtest.h>
#include "vbic/geometry/point_cloud.hpp"

#include "support/expect_rejects.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <cmath>
#include <numbers>
#include <random>

namespace vbic::sim {
namespace {

using geometry::Posed;
using geometry::Wrenchd;

io::TriangleMesh wall_mesh(double size_m, int cells) { return testing::wall_facing_plus_x(size_m, cells); }

// A wall facing the tool: the plane x_W = x_wall with its normal towards −x_W.
Posed wall_facing_minus_x(double x_wall) {
  Posed X_WT = Posed::Identity();
  X_WT.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_WT.translation() = Eigen::Vector3d(x_wall, 0, 0);
  return X_WT;
}

robot::MultirotorDescription hexarotor() { return robot::make_tilted_hexarotor(); }

Eigen::VectorXd hover_thrusts(const robot::MultirotorDescription& robot, double g) {
  const Eigen::MatrixXd M = robot::wrench_map(robot);
  Wrenchd W_g = Wrenchd::Zero();
  W_g[5] = robot.mass_kg * g;
  return M.fullPivLu().solve(W_g);
}

TEST(World, FreeFallMatchesHalfGTSquared) {
  WorldParams params;
  World world(hexarotor(), params);
  BodyState start;
  start.X_WB.translation() = Eigen::Vector3d(0, 0, 10);
  world.reset_robot(start, Eigen::VectorXd::Zero(6));
  for (int k = 0; k < 1000; ++k) world.step();
  const double t = world.time_s();
  ASSERT_NEAR(t, 1.0, 1e-12);
  const double drop = 10.0 - world.body_state().X_WB.translation().z();
  // Semi-implicit Euler: drop = g t²/2 + g h t/2, i.e. within h/t = 0.1 % of the law.
  EXPECT_NEAR(drop, 0.5 * params.gravity_mps2 * t * t, 0.5 * params.gravity_mps2 * t * params.step_s * 1.01);
  EXPECT_NEAR(world.body_state().V_B.tail<3>().z(), -params.gravity_mps2 * t, 1e-9);
}

TEST(World, HoverThrustsGiveZeroAcceleration) {
  const auto robot = hexarotor();
  WorldParams params;
  World world(robot, params);
  const Eigen::VectorXd hover = hover_thrusts(robot, params.gravity_mps2);
  ASSERT_TRUE((hover.array() > 0).all() && (hover.array() < robot.max_thrust_N).all());
  BodyState start;
  start.X_WB.translation() = Eigen::Vector3d(0, 0, 1.5);
  // Motors start at rest and settle to the hover command (τ = 18 ms: 0.5 s is 27 τ).
  world.reset_robot(start, Eigen::VectorXd::Zero(6));
  world.command_thrusts(hover);
  for (int k = 0; k < 500; ++k) world.step();
  EXPECT_LT((world.rotor_thrusts_N() - hover).norm(), 1e-9);
  const BodyState before = world.body_state();
  world.step();
  const BodyState after = world.body_state();
  const Eigen::Vector3d a_W =
      (after.X_WB.linear() * after.V_B.tail<3>() - before.X_WB.linear() * before.V_B.tail<3>()) / params.step_s;
  const Eigen::Vector3d alpha = (after.V_B.head<3>() - before.V_B.head<3>()) / params.step_s;
  EXPECT_LT(a_W.norm(), 1e-6);
  EXPECT_LT(alpha.norm(), 1e-6);
}

TEST(World, PlantFeelsTheWrenchMLambda) {
  const auto robot = hexarotor();
  WorldParams params;
  params.gravity_mps2 = 0;
  const Eigen::MatrixXd M = robot::wrench_map(robot);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> thrust(0.0, robot.max_thrust_N);
  for (int trial = 0; trial < 5; ++trial) {
    World world(robot, params);
    Eigen::VectorXd lambda(6);
    for (auto& l : lambda) l = thrust(rng);
    BodyState start;
    start.X_WB.linear() = geometry::exp_so3(Eigen::Vector3d(0.3 * trial, -0.2, 0.1));
    world.reset_robot(start, lambda);
    world.step();
    const BodyState s = world.body_state();
    // From rest one step gives Δv = h f / m and Δω = h J⁻¹ m (no gyroscopic term at ω = 0).
    const Wrenchd expected = M * lambda;
    // Compared in W: the body has turned by ω h during the step.
    const Eigen::Vector3d force_B =
        start.X_WB.linear().transpose() * s.X_WB.linear() * robot.mass_kg * s.V_B.tail<3>() / params.step_s;
    const Eigen::Vector3d moment_B = robot.inertia_B * s.V_B.head<3>() / params.step_s;
    EXPECT_LT((force_B - expected.tail<3>()).norm(), 1e-9 * expected.norm()) << "trial " << trial;
    EXPECT_LT((moment_B - expected.head<3>()).norm(), 1e-6 * expected.norm()) << "trial " << trial;
    EXPECT_LT((world.rotor_wrench_B() - expected).norm(), 1e-12 * expected.norm());
  }
}

// ODE integrates the gyroscopic term implicitly (stable, first order): the momentum drift over
// a tumble must be small at 1 kHz and halve with the step, i.e. vanish in the limit.
TEST(World, AngularMomentumIsConservedInTorqueFreeFlight) {
  const auto robot = hexarotor();
  auto drift = [&](double step_s) {
    WorldParams params;
    params.gravity_mps2 = 0;
    params.step_s = step_s;
    World world(robot, params);
    BodyState start;
    start.V_B.head<3>() = Eigen::Vector3d(1.5, -0.7, 2.0);  // 150°/s about no principal axis
    start.V_B.tail<3>() = Eigen::Vector3d(0.3, 0, 0);
    world.reset_robot(start, Eigen::VectorXd::Zero(6));
    auto momentum_W = [&] {
      const BodyState s = world.body_state();
      return Eigen::Vector3d(s.X_WB.linear() * robot.inertia_B * s.V_B.head<3>());
    };
    const Eigen::Vector3d L0 = momentum_W();
    double worst = 0;
    while (world.time_s() < 5.0 - 1e-9) {
      world.step();
      worst = std::max(worst, (momentum_W() - L0).norm() / L0.norm());
      EXPECT_NEAR((world.body_state().X_WB.linear() * world.body_state().V_B.tail<3>()).x(), 0.3, 1e-12);
    }
    return worst;
  };
  const double coarse = drift(1e-3);
  const double fine = drift(0.5e-3);
  EXPECT_LT(coarse, 2e-3);
  EXPECT_NEAR(fine / coarse, 0.5, 0.1);
}

// Linear drag: under a constant push F the vehicle reaches the terminal speed F / d.
TEST(World, BodyDragGivesTheTerminalSpeed) {
  const auto robot = hexarotor();
  WorldParams params;
  params.gravity_mps2 = 0;
  params.linear_drag_N_s_per_m = 2.0;
  World world(robot, params);
  world.reset_robot(BodyState{}, Eigen::VectorXd::Zero(6));
  Wrenchd push = Wrenchd::Zero();
  push[4] = 1.0;
  world.set_disturbance_W(push);
  for (int k = 0; k < 20000; ++k) world.step();  // 16 time constants m / d
  EXPECT_NEAR(world.body_state().V_B.tail<3>().y(), 1.0 / params.linear_drag_N_s_per_m, 1e-4);
}

// Gusts: a zero-mean force with the stated spread and correlation time, repeatable per seed.
TEST(World, WindGustsHaveTheStatedSpread) {
  const auto robot = hexarotor();
  WorldParams params;
  params.gravity_mps2 = 0;
  params.wind.gust_force_std_N = 0.8;
  params.wind.gust_time_constant_s = 0.05;
  params.wind.mean_force_W = Eigen::Vector3d(0.5, 0, 0);
  World world(robot, params);
  world.reset_robot(BodyState{}, Eigen::VectorXd::Zero(6));
  // Force from the velocity change per step: F = m Δv / h.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum_sq = Eigen::Vector3d::Zero();
  const int n = 100000;
  Eigen::Vector3d v_prev = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    world.step();
    const BodyState s = world.body_state();
    const Eigen::Vector3d v = s.X_WB.linear() * s.V_B.tail<3>();
    const Eigen::Vector3d f = robot.mass_kg * (v - v_prev) / params.step_s;
    v_prev = v;
    sum += f;
    sum_sq += f.cwiseProduct(f);
  }
  const Eigen::Vector3d mean = sum / n;
  const Eigen::Vector3d std = (sum_sq / n - mean.cwiseProduct(mean)).cwiseSqrt();
  EXPECT_NEAR(mean.x(), 0.5, 0.05);  // 100 s hold 2000 correlation times: ±0.8/√1000
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(std[i], 0.8, 0.08) << i;
}

TEST(World, SameInputsGiveIdenticalStates) {
  const auto robot = hexarotor();
  WorldParams params;
  params.wind.gust_force_std_N = 1.0;
  auto run = [&] {
    World world(robot, params);
    world.add_target(wall_mesh(2.0, 8), wall_facing_minus_x(1.0));
    BodyState start;
    start.X_WB.translation() = Eigen::Vector3d(0.2, 0, 1);
    start.V_B.tail<3>() = Eigen::Vector3d(0.5, 0.1, 0);
    world.reset_robot(start, hover_thrusts(robot, params.gravity_mps2));
    for (int k = 0; k < 800; ++k) world.step();
    return world.body_state();
  };
  const BodyState a = run();
  const BodyState b = run();
  EXPECT_EQ(a.X_WB.matrix(), b.X_WB.matrix());
  EXPECT_EQ(a.V_B, b.V_B);
}

TEST(World, RejectsBadInput) {
  const auto robot = hexarotor();
  World world(robot);
  EXPECT_THROW(world.command_thrusts(Eigen::VectorXd::Zero(4)), std::invalid_argument);
  EXPECT_THROW(world.command_thrusts(Eigen::VectorXd::Constant(6, NAN)), std::invalid_argument);
  Posed bad = Posed::Identity();
  bad.linear() *= 2.0;
  EXPECT_THROW(world.add_target(wall_mesh(1.0, 2), bad), std::invalid_argument);
  EXPECT_THROW(world.set_target_motion(3, Posed::Identity()), std::invalid_argument);
  WorldParams params;
  params.step_s = 0;
  EXPECT_THROW(World(robot, params), std::invalid_argument);
  params = {};
  params.contact.stiffness_N_per_m = -1;
  EXPECT_THROW(World(robot, params), std::invalid_argument);
}

TEST(World, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const auto robot = hexarotor();
  const auto params_with = [&](auto change) {
    return [=] {
      WorldParams p;
      change(p);
      World w(robot, p);
    };
  };
  World world(robot);
  world.add_target(wall_mesh(1.0, 2), wall_facing_minus_x(1.0));
  const auto at = [](Eigen::Vector3d p) {
    Posed X = Posed::Identity();
    X.translation() = p;
    return X;
  };
  const auto state = [&](Eigen::Vector3d p, geometry::Twistd V = geometry::Twistd::Zero()) {
    BodyState s;
    s.X_WB = at(p);
    s.V_B = V;
    return s;
  };
  const auto twist = [](int i, double v) {
    geometry::Twistd V = geometry::Twistd::Zero();
    V[i] = v;
    return V;
  };
  const Eigen::VectorXd hover = hover_thrusts(robot, 9.81);
  io::TriangleMesh far_mesh = wall_mesh(1.0, 2);
  far_mesh.positions[0].x() = 1e30f;
  io::TriangleMesh empty_mesh;
  robot::MultirotorDescription invalid = robot;
  invalid.mass_kg = kNaN;
  vbic::testing::expect_all_rejected({
      {"invalid robot", [&] { World w(invalid); }, "mass_kg"},
      {"step NaN", params_with([&](auto& p) { p.step_s = kNaN; }), "step_s"},
      {"step 1 s", params_with([](auto& p) { p.step_s = 1.0; }), "step_s"},
      {"gravity inf", params_with([&](auto& p) { p.gravity_mps2 = kInf; }), "gravity_mps2"},
      {"contact NaN", params_with([&](auto& p) { p.contact.damping_N_s_per_m = kNaN; }), "damping_N_s_per_m"},
      {"drag NaN", params_with([&](auto& p) { p.linear_drag_N_s_per_m = kNaN; }), "linear_drag_N_s_per_m"},
      {"drag so strong a step reverses the velocity", params_with([](auto& p) { p.linear_drag_N_s_per_m = 1e4; }), "linear_drag_N_s_per_m"},
      {"wind NaN", params_with([&](auto& p) { p.wind.mean_force_W.x() = kNaN; }), "mean_force_W"},
      {"wind 1e300", params_with([&](auto& p) { p.wind.mean_force_W.x() = kHuge; }), "mean_force_W"},
      {"gusts inf", params_with([&](auto& p) { p.wind.gust_force_std_N = kInf; }), "gust_force_std_N"},
      {"gusts 1e300", params_with([&](auto& p) { p.wind.gust_force_std_N = kHuge; }), "gust_force_std_N"},
      {"gust time 0", params_with([](auto& p) { p.wind.gust_time_constant_s = 0; }), "gust_time_constant_s"},
      {"empty mesh", [&] { (void)world.add_target(empty_mesh, Posed::Identity()); }, "mesh"},
      {"mesh 1e30 away", [&] { (void)world.add_target(far_mesh, Posed::Identity()); }, "position 0"},
      {"target pose NaN", [&] { (void)world.add_target(wall_mesh(1.0, 2), at({kNaN, 0, 0})); }, "X_WT"},
      {"target pose 1e300", [&] { (void)world.add_target(wall_mesh(1.0, 2), at({kHuge, 0, 0})); }, "X_WT"},
      {"motion of target -1", [&] { world.set_target_motion(-1, Posed::Identity()); }, "no target -1"},
      {"motion to 1e300", [&] { world.set_target_motion(0, at({0, kHuge, 0})); }, "X_WT"},
      {"motion twist NaN", [&] { world.set_target_motion(0, Posed::Identity(), twist(0, kNaN)); }, "V_T"},
      {"motion twist 1e300", [&] { world.set_target_motion(0, Posed::Identity(), twist(3, kHuge)); }, "V_T"},
      {"pose of target 5", [&] { (void)world.target_pose(5); }, "index"},
      {"reset NaN", [&] { world.reset_robot(state({kNaN, 0, 1}), hover); }, "X_WB"},
      {"reset 1e300 away", [&] { world.reset_robot(state({kHuge, 0, 1}), hover); }, "X_WB"},
      {"reset twist inf", [&] { world.reset_robot(state({0, 0, 1}, twist(4, kInf)), hover); }, "V_B"},
      {"reset spinning at 1e300 rad/s (ODE aborts)", [&] { world.reset_robot(state({0, 0, 1}, twist(0, kHuge)), hover); }, "V_B"},
      {"reset moving at 1e300 m/s", [&] { world.reset_robot(state({0, 0, 1}, twist(3, kHuge)), hover); }, "V_B"},
      {"reset with no thrusts", [&] { world.reset_robot(state({0, 0, 1}), Eigen::VectorXd()); }, "thrusts"},
      {"thrusts NaN", [&] { world.command_thrusts(Eigen::VectorXd::Constant(6, kNaN)); }, "finite"},
      {"disturbance NaN", [&] { world.set_disturbance_W(twist(2, kNaN)); }, "wrench"},
      {"disturbance 1e300", [&] { world.set_disturbance_W(twist(5, kHuge)); }, "wrench"},
  });
  // A state driven out of the simulable range stops the simulation with an exception instead
  // of ODE's abort (a torque at the bound spins the light body past 1e4 rad/s in a few steps).
  World spun(robot);
  spun.reset_robot(state({0, 0, 1}), hover);
  spun.set_disturbance_W(twist(0, 1e6));
  vbic::testing::expect_rejected<std::runtime_error>({"diverged", [&] {
                                                         for (int k = 0; k < 100000; ++k) spun.step();
                                                       }, "simulable range"});
}

}  // namespace
}  // namespace vbic::sim
