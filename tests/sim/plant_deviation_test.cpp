#include "vbic/sim/plant_deviation.hpp"

#include "support/expect_rejects.hpp"
#include "support/test_meshes.hpp"
#include "vbic/sim/world.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <cmath>
#include <numbers>

namespace vbic::sim {
namespace {

using geometry::Wrenchd;

constexpr double kDeg = std::numbers::pi / 180.0;

robot::MultirotorDescription hexarotor() { return robot::make_tilted_hexarotor(); }

// The thrusts the description hovers with: M λ = (0, m g).
Eigen::VectorXd hover_thrusts(const robot::MultirotorDescription& robot, double g) {
  Wrenchd W = Wrenchd::Zero();
  W[5] = robot.mass_kg * g;
  return Eigen::MatrixXd(robot::wrench_map(robot)).fullPivLu().solve(W);
}

PlantTolerances realistic() {
  PlantTolerances t;
  t.mass = 0.05;
  t.inertia = 0.05;
  t.com_offset_m = 0.01;
  t.rotor_tilt_deg = 1.0;
  t.rotor_position_m = 0.003;
  t.thrust_coefficient = 0.05;
  t.drag_coefficient = 0.05;
  t.motor_time_constant = 0.2;
  t.idle_thrust_N = 0.5;
  t.max_thrust_N = 12.0;
  t.max_thrust_rate_N_per_s = 200.0;
  return t;
}

// The world's linear and angular acceleration over one step from rest (W, body axes).
struct Acceleration {
  Eigen::Vector3d a_W, alpha_B;
};
Acceleration one_step_from_rest(World& world, const Eigen::VectorXd& thrusts) {
  BodyState start;
  start.X_WB.translation() = Eigen::Vector3d(0, 0, 2);
  world.reset_robot(start, thrusts);
  world.step();
  const BodyState s = world.body_state();
  return {s.X_WB.linear() * s.V_B.tail<3>() / world.step_s(), s.V_B.head<3>() / world.step_s()};
}

TEST(PlantDeviation, AllZeroTolerancesGiveTheExactPlant) {
  const auto robot = hexarotor();
  for (std::uint64_t seed : {0u, 1u, 77u}) {
    const PlantDeviation d = draw_plant_deviation(PlantTolerances{}, robot, seed);
    EXPECT_TRUE(d.exact());
    EXPECT_TRUE(d.rotors.empty());
    const Eigen::MatrixXd M = true_wrench_map(robot, d), M0 = robot::wrench_map(robot);
    EXPECT_EQ(M, M0);  // bit for bit
  }
  // A rotor list of defaults is exact too.
  PlantDeviation d;
  d.rotors.resize(6);
  EXPECT_TRUE(d.exact());
}

TEST(PlantDeviation, TheExactPlantFliesBitForBitAsTheDescription) {
  const auto robot = hexarotor();
  auto run = [&](const PlantDeviation& d) {
    WorldParams p;
    p.plant = d;
    World world(robot, p);
    BodyState start;
    start.X_WB.translation() = Eigen::Vector3d(0.1, 0.2, 1);
    start.V_B << 0.3, -0.1, 0.2, 0.5, 0.1, 0;
    world.reset_robot(start, hover_thrusts(robot, p.gravity_mps2));
    Eigen::VectorXd cmd = hover_thrusts(robot, p.gravity_mps2);
    for (int k = 0; k < 300; ++k) {
      cmd[k % 6] += 0.01 * (k % 7) - 0.02;
      world.command_thrusts(cmd);
      world.step();
    }
    return std::make_pair(world.body_state(), world.kinetic_energy_J());
  };
  PlantDeviation listed;
  listed.rotors.resize(6);
  const auto [a, ka] = run(PlantDeviation{});
  const auto [b, kb] = run(draw_plant_deviation(PlantTolerances{}, robot, 5));
  const auto [c, kc] = run(listed);
  EXPECT_EQ(a.X_WB.matrix(), b.X_WB.matrix());
  EXPECT_EQ(a.V_B, b.V_B);
  EXPECT_EQ(a.X_WB.matrix(), c.X_WB.matrix());
  EXPECT_EQ(ka, kb);
  EXPECT_EQ(ka, kc);
}

TEST(PlantDeviation, DrawIsDeterministicPerSeedAndWithinTolerances) {
  const auto robot = hexarotor();
  const PlantTolerances t = realistic();
  const PlantDeviation a = draw_plant_deviation(t, robot, 3), b = draw_plant_deviation(t, robot, 3);
  const PlantDeviation other = draw_plant_deviation(t, robot, 4);
  EXPECT_FALSE(a.exact());
  EXPECT_EQ(a.mass_scale, b.mass_scale);
  EXPECT_EQ(a.com_offset_B, b.com_offset_B);
  ASSERT_EQ(a.rotors.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(a.rotors[i].tilt_B, b.rotors[i].tilt_B);
    EXPECT_EQ(a.rotors[i].thrust_scale, b.rotors[i].thrust_scale);
  }
  EXPECT_NE(a.mass_scale, other.mass_scale);
  EXPECT_NE(a.com_offset_B, other.com_offset_B);
  // Within the bounds, over many seeds, and spread over them.
  double lo = 2, hi = 0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const PlantDeviation d = draw_plant_deviation(t, robot, seed);
    EXPECT_LE(std::abs(d.mass_scale - 1), t.mass);
    lo = std::min(lo, d.mass_scale);
    hi = std::max(hi, d.mass_scale);
    EXPECT_LE((d.inertia_scale.array() - 1).abs().maxCoeff(), t.inertia);
    EXPECT_LE(d.com_offset_B.norm(), t.com_offset_m);
    for (std::size_t i = 0; i < 6; ++i) {
      const RotorDeviation& r = d.rotors[i];
      EXPECT_LE(r.tilt_B.norm(), t.rotor_tilt_deg * kDeg + 1e-15);
      EXPECT_NEAR(r.tilt_B.dot(robot.rotors[i].n_B), 0.0, 1e-15);  // a tilt, not a turn about the axis
      EXPECT_LE(r.p_offset_B.norm(), t.rotor_position_m);
      EXPECT_LE(std::abs(r.thrust_scale - 1), t.thrust_coefficient);
      EXPECT_LE(std::abs(r.drag_scale - 1), t.drag_coefficient);
      EXPECT_LE(std::abs(r.time_constant_scale - 1), t.motor_time_constant);
    }
    EXPECT_EQ(d.idle_thrust_N, t.idle_thrust_N);
    EXPECT_EQ(d.max_thrust_N, t.max_thrust_N);
    EXPECT_EQ(d.max_thrust_rate_N_per_s, t.max_thrust_rate_N_per_s);
    EXPECT_NO_THROW(d.validate(robot));
  }
  EXPECT_LT(lo, 0.96);
  EXPECT_GT(hi, 1.04);
}

TEST(PlantDeviation, EachQuantityKeepsItsDrawWhenAnotherToleranceChanges) {
  const auto robot = hexarotor();
  PlantTolerances mass_only;
  mass_only.mass = 0.05;
  PlantTolerances both = mass_only;
  both.com_offset_m = 0.01;
  both.thrust_coefficient = 0.05;
  const PlantDeviation a = draw_plant_deviation(mass_only, robot, 9), b = draw_plant_deviation(both, robot, 9);
  EXPECT_EQ(a.mass_scale, b.mass_scale);
  EXPECT_TRUE(a.com_offset_B.isZero(0));
  EXPECT_GT(b.com_offset_B.norm(), 0);
  for (const RotorDeviation& r : a.rotors) EXPECT_EQ(r.thrust_scale, 1.0);  // its tolerance was 0: exactly 1
}

TEST(PlantDeviation, TrueWrenchMapFollowsTheBuild) {
  const auto robot = hexarotor();
  const Eigen::MatrixXd M0 = robot::wrench_map(robot);
  PlantDeviation d;
  d.rotors.resize(6);
  d.rotors[2].thrust_scale = 0.9;
  d.com_offset_B = Eigen::Vector3d(0.01, -0.005, 0.002);
  d.rotors[4].tilt_B = robot.rotors[4].n_B.unitOrthogonal() * (1.0 * kDeg);
  d.rotors[1].drag_scale = 1.1;
  const Eigen::MatrixXd M = true_wrench_map(robot, d);
  for (int i = 0; i < 6; ++i) {
    const robot::Rotor& r = robot.rotors[static_cast<std::size_t>(i)];
    const double g = d.rotors[static_cast<std::size_t>(i)].thrust_scale;
    const Eigen::Vector3d n = i == 4 ? Eigen::Vector3d(Eigen::AngleAxisd(1.0 * kDeg, r.n_B.unitOrthogonal()) * r.n_B) : r.n_B;
    EXPECT_LT((M.col(i).tail<3>() - g * n).norm(), 1e-12) << i;
    // About the true centre of mass: the lever is p − c; the drag term c_i n.
    const double c = robot.drag_to_thrust_m * d.rotors[static_cast<std::size_t>(i)].drag_scale;
    const Eigen::Vector3d torque = g * ((r.p_BR - d.com_offset_B).cross(n) - r.spin * c * n);
    EXPECT_LT((M.col(i).head<3>() - torque).norm(), 1e-12) << i;
  }
  EXPECT_GT((M - M0).norm(), 1e-3);
}

// m_true = 1.05 m: the model's hover thrusts leave the vehicle sinking at g (1/1.05 − 1), and
// 1.05 times them hover it; the hover thrust moves with the mass by exactly the mass error.
TEST(PlantDeviation, HoverThrustMovesWithTheMassError) {
  const auto robot = hexarotor();
  WorldParams p;
  p.plant.mass_scale = 1.05;
  World world(robot, p);
  EXPECT_DOUBLE_EQ(world.true_mass_kg(), 1.05 * robot.mass_kg);
  EXPECT_EQ(world.robot().mass_kg, robot.mass_kg);  // the model stays the description
  const Eigen::VectorXd hover = hover_thrusts(robot, p.gravity_mps2);
  const Acceleration sag = one_step_from_rest(world, hover);
  EXPECT_NEAR(sag.a_W.z(), p.gravity_mps2 * (1 / 1.05 - 1), 1e-9);
  EXPECT_NEAR(sag.a_W.head<2>().norm(), 0.0, 1e-9);
  const Acceleration held = one_step_from_rest(world, 1.05 * hover);
  EXPECT_NEAR(held.a_W.norm(), 0.0, 1e-9);
  EXPECT_NEAR(held.alpha_B.norm(), 0.0, 1e-9);
}

// Every rotor 5 % weaker than its model: the hover needs the commands over 0.95.
TEST(PlantDeviation, ThrustScaleActsAsTheThrustCoefficient) {
  const auto robot = hexarotor();
  WorldParams p;
  p.plant.rotors.resize(6);
  for (RotorDeviation& r : p.plant.rotors) r.thrust_scale = 0.95;
  World world(robot, p);
  const Eigen::VectorXd hover = hover_thrusts(robot, p.gravity_mps2);
  EXPECT_NEAR(one_step_from_rest(world, hover).a_W.z(), -0.05 * p.gravity_mps2, 1e-9);
  EXPECT_NEAR(one_step_from_rest(world, hover / 0.95).a_W.norm(), 0.0, 1e-9);
}

// The centre of mass 1 cm ahead of B: the model's hover thrusts push through B, so gravity has a
// lever of 1 cm about the centre of mass: τ = −c × (m g ẑ), a pitch of m g · 1 cm, nose down.
TEST(PlantDeviation, ComOffsetGivesTheExpectedTorque) {
  const auto robot = hexarotor();
  WorldParams p;
  p.plant.com_offset_B = Eigen::Vector3d(0.01, 0, 0);
  World world(robot, p);
  const Eigen::VectorXd hover = hover_thrusts(robot, p.gravity_mps2);
  const Acceleration a = one_step_from_rest(world, hover);
  const Eigen::Vector3d torque = -p.plant.com_offset_B.cross(Eigen::Vector3d(0, 0, robot.mass_kg * p.gravity_mps2));
  EXPECT_NEAR(torque.y(), robot.mass_kg * p.gravity_mps2 * 0.01, 1e-12);
  EXPECT_LT((robot.inertia_B * a.alpha_B - torque).norm(), 1e-6 * torque.norm());
  EXPECT_LT((world.rotor_wrench_B().head<3>() - torque).norm(), 1e-12);
  // The force is the same: the centre of mass does not accelerate (B does, turning about it).
  const BodyState s = world.body_state();
  const Eigen::Vector3d v_C = s.V_B.tail<3>() + s.V_B.head<3>().cross(p.plant.com_offset_B);
  EXPECT_NEAR(v_C.norm() / p.step_s, 0.0, 1e-9);
}

// With the centre of mass off B, the world still reports B: a reset pose and twist come back,
// and the kinetic energy is the centre of mass's.
TEST(PlantDeviation, ComOffsetKeepsBAsTheReportedFrame) {
  const auto robot = hexarotor();
  WorldParams p;
  p.gravity_mps2 = 0;
  p.plant.com_offset_B = Eigen::Vector3d(0.01, -0.02, 0.005);
  World world(robot, p);
  BodyState start;
  start.X_WB.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  start.X_WB.translation() = Eigen::Vector3d(1, 2, 3);
  start.V_B << 0.5, -0.3, 0.8, 0.2, 0.1, -0.1;
  world.reset_robot(start, Eigen::VectorXd::Zero(6));
  const BodyState s = world.body_state();
  EXPECT_LT((s.X_WB.matrix() - start.X_WB.matrix()).norm(), 1e-12);
  EXPECT_LT((s.V_B - start.V_B).norm(), 1e-12);
  const Eigen::Vector3d w = start.V_B.head<3>(), v_C = start.V_B.tail<3>() + w.cross(p.plant.com_offset_B);
  EXPECT_NEAR(world.kinetic_energy_J(), 0.5 * robot.mass_kg * v_C.squaredNorm() + 0.5 * w.dot(robot.inertia_B * w), 1e-12);
  // Torque-free: C moves in a straight line, B turns about it.
  const Eigen::Vector3d p_WC0 = start.X_WB * p.plant.com_offset_B;
  for (int k = 0; k < 500; ++k) world.step();
  const BodyState later = world.body_state();
  const Eigen::Vector3d p_WC = later.X_WB * p.plant.com_offset_B;
  EXPECT_LT((p_WC - (p_WC0 + world.time_s() * (start.X_WB.linear() * v_C))).norm(), 1e-9);
}

// The tool's tip is where the description puts it in B, wherever the centre of mass is.
TEST(PlantDeviation, TheTipTouchesWhereTheDescriptionPutsIt) {
  const auto robot = hexarotor();
  for (const Eigen::Vector3d& c : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.03, 0.02, -0.01)}) {
    WorldParams p;
    p.gravity_mps2 = 0;
    p.plant.com_offset_B = c;
    World world(robot, p);
    const double x_tip = robot.tool.p_B_tip_centre().x() + robot.tool.tip_radius_m;
    geometry::Posed X_WT = geometry::Posed::Identity();
    X_WT.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X_WT.translation() = Eigen::Vector3d(x_tip - 0.001, 0, 0);  // the tip 1 mm into the wall
    world.add_target(testing::wall_facing_plus_x(1.0, 4), X_WT);
    world.reset_robot(BodyState{}, Eigen::VectorXd::Zero(6));
    world.step();
    ASSERT_TRUE(world.contact().in_contact) << c.transpose();
    EXPECT_NEAR(world.contact().p_W.x(), x_tip - 0.001, 2e-3) << c.transpose();
    EXPECT_NEAR(world.contact().penetration_m, 0.001, 2e-4) << c.transpose();
  }
}

// A slew limit of 100 N/s: no motor moves by more than 0.1 N in a 1 ms step, and a step of the
// command from 2 N to 10 N takes at least 80 ms (the lag alone moves 0.42 N in the first step).
TEST(PlantDeviation, SlewLimitBoundsTheRotorRate) {
  const auto robot = hexarotor();
  WorldParams p;
  p.gravity_mps2 = 0;
  p.plant.max_thrust_rate_N_per_s = 100.0;
  World world(robot, p);
  world.reset_robot(BodyState{}, Eigen::VectorXd::Constant(6, 2.0));
  world.command_thrusts(Eigen::VectorXd::Constant(6, 10.0));
  Eigen::VectorXd before = world.rotor_thrusts_N();
  double fastest = 0;
  int steps_to_9 = -1;
  for (int k = 0; k < 300; ++k) {
    world.step();
    fastest = std::max(fastest, (world.rotor_thrusts_N() - before).cwiseAbs().maxCoeff());
    before = world.rotor_thrusts_N();
    if (steps_to_9 < 0 && before.minCoeff() >= 9.0) steps_to_9 = k + 1;
  }
  EXPECT_LE(fastest, 0.1 + 1e-12);
  EXPECT_NEAR(fastest, 0.1, 1e-12);  // it is the limit that binds
  EXPECT_GE(steps_to_9, 70);
  EXPECT_NEAR(before.minCoeff(), 10.0, 1e-4);  // and the motors still get there
  // Without the limit the lag's first step is (1 − e^(−h/τ)) · 8 N.
  WorldParams plain;
  plain.gravity_mps2 = 0;
  World free(robot, plain);
  free.reset_robot(BodyState{}, Eigen::VectorXd::Constant(6, 2.0));
  free.command_thrusts(Eigen::VectorXd::Constant(6, 10.0));
  free.step();
  EXPECT_NEAR(free.rotor_thrusts_N()[0] - 2.0, 8.0 * (1 - std::exp(-1e-3 / robot.motor_time_constant_s)), 1e-12);
}

// Idle and top speed: the armed motors never go below idle, nor above their top speed.
TEST(PlantDeviation, IdleThrustFloorAndTopSpeedHold) {
  const auto robot = hexarotor();
  WorldParams p;
  p.gravity_mps2 = 0;
  p.plant.idle_thrust_N = 0.5;
  p.plant.max_thrust_N = 11.0;
  World world(robot, p);
  world.reset_robot(BodyState{}, Eigen::VectorXd::Zero(6));
  EXPECT_EQ(world.rotor_thrusts_N(), Eigen::VectorXd::Constant(6, 0.5));
  Eigen::VectorXd cmd(6);
  cmd << 0, -3, 0.2, 12.5, 20, 5;
  world.command_thrusts(cmd);
  for (int k = 0; k < 400; ++k) {
    world.step();
    EXPECT_GE(world.rotor_thrusts_N().minCoeff(), 0.5);
    EXPECT_LE(world.rotor_thrusts_N().maxCoeff(), 11.0);
  }
  Eigen::VectorXd settled(6);
  settled << 0.5, 0.5, 0.5, 11.0, 11.0, 5;
  EXPECT_LT((world.rotor_thrusts_N() - settled).norm(), 1e-6);
}

// τ_true = 1.2 τ: a step of the command reaches 1 − 1/e of its way after 1.2 τ.
TEST(PlantDeviation, MotorTimeConstantScaleSlowsTheMotor) {
  const auto robot = hexarotor();
  WorldParams p;
  p.gravity_mps2 = 0;
  p.plant.rotors.resize(6);
  for (RotorDeviation& r : p.plant.rotors) r.time_constant_scale = 1.2;
  World world(robot, p);
  world.reset_robot(BodyState{}, Eigen::VectorXd::Zero(6));
  world.command_thrusts(Eigen::VectorXd::Constant(6, 1.0));
  const double tau = 1.2 * robot.motor_time_constant_s;
  const int steps = static_cast<int>(std::lround(tau / p.step_s));
  for (int k = 0; k < steps; ++k) world.step();
  EXPECT_NEAR(world.rotor_thrusts_N()[0], 1 - std::exp(-steps * p.step_s / tau), 1e-12);
}

TEST(PlantDeviation, RejectsBadValues) {
  using testing::kNaN;
  const auto robot = hexarotor();
  auto with = [&](auto change) {
    return [=] {
      PlantDeviation d;
      change(d);
      d.validate(robot);
    };
  };
  auto tol = [&](auto change) {
    return [=] {
      PlantTolerances t;
      change(t);
      (void)draw_plant_deviation(t, robot, 1);
    };
  };
  testing::expect_all_rejected({
      {"mass NaN", with([](PlantDeviation& d) { d.mass_scale = kNaN; }), "mass_scale"},
      {"mass 3", with([](PlantDeviation& d) { d.mass_scale = 3; }), "mass_scale"},
      {"inertia 0", with([](PlantDeviation& d) { d.inertia_scale.y() = 0; }), "inertia_scale[1]"},
      {"com 1 m", with([](PlantDeviation& d) { d.com_offset_B.x() = 1; }), "com_offset_B"},
      {"5 rotors", with([](PlantDeviation& d) { d.rotors.resize(5); }), "one per rotor"},
      {"tilt 20°", with([](PlantDeviation& d) { d.rotors.resize(6); d.rotors[3].tilt_B.x() = 0.35; }), "rotors[3].tilt_B"},
      {"thrust 0", with([](PlantDeviation& d) { d.rotors.resize(6); d.rotors[0].thrust_scale = 0; }), "rotors[0].thrust_scale"},
      {"idle -1", with([](PlantDeviation& d) { d.idle_thrust_N = -1; }), "idle_thrust_N"},
      {"idle above top", with([](PlantDeviation& d) { d.idle_thrust_N = 5; d.max_thrust_N = 4; }), "idle thrust"},
      {"rate NaN", with([](PlantDeviation& d) { d.max_thrust_rate_N_per_s = kNaN; }), "max_thrust_rate_N_per_s"},
      {"tol mass 0.6", tol([](PlantTolerances& t) { t.mass = 0.6; }), "mass"},
      {"tol com NaN", tol([](PlantTolerances& t) { t.com_offset_m = kNaN; }), "com_offset_m"},
      {"tol tilt -1", tol([](PlantTolerances& t) { t.rotor_tilt_deg = -1; }), "rotor_tilt_deg"},
      {"world", [&] { WorldParams p; p.plant.mass_scale = 0.1; World w(robot, p); }, "mass_scale"},
  });
}

}  // namespace
}  // namespace vbic::sim
