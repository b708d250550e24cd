// The closed loop in free flight: hover, full actuation, steps, passivity (issue 4's evidence).
#include "vbic/scenario/flight_loop.hpp"

#include "vbic/geometry/so3.hpp"
#include "vbic/autonomy/default_gains.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <cmath>
#include <cstdio>
#include <optional>
#include <numbers>

namespace vbic::scenario {
namespace {

using geometry::Posed;

constexpr double kDeg = std::numbers::pi / 180.0;

struct Rig {
  robot::MultirotorDescription robot = robot::make_tilted_hexarotor();
  sim::World world{robot};
  FlightLoopParams params;

  explicit Rig(const Eigen::Vector3d& p_WB = Eigen::Vector3d(0, 0, 1.5)) {
    sim::BodyState start;
    start.X_WB.translation() = p_WB;
    world.reset_robot(start, hover_thrusts());
    params.gains = autonomy::free_flight_gains(robot);
  }
  Eigen::VectorXd hover_thrusts() const {
    geometry::Wrenchd W = geometry::Wrenchd::Zero();
    W[5] = robot.mass_kg * 9.81;
    return Eigen::MatrixXd(robot::wrench_map(robot)).fullPivLu().solve(W);
  }
  // D placed where E is when B is at X_WB.
  Posed tool_at(const Posed& X_WB) const { return X_WB * robot.tool.X_BE; }
};

double angle_between(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b) {
  return geometry::log_so3(Eigen::Matrix3d(R_a.transpose() * R_b)).norm();
}

TEST(FlightLoop, HoverHoldsPositionAndAttitudeUnderMotionCaptureNoise) {
  Rig rig;
  const Posed X_WB_goal = rig.world.body_state().X_WB;
  FlightLoop loop(rig.world, rig.params);
  loop.hold(rig.tool_at(X_WB_goal));
  double worst_position = 0, worst_attitude = 0;
  loop.run_for(6.0, [&](const LoopSample& s) {
    if (s.time_s < 1.0) return;
    worst_position = std::max(worst_position, (s.X_WB.translation() - X_WB_goal.translation()).norm());
    worst_attitude = std::max(worst_attitude, angle_between(s.X_WB.linear(), X_WB_goal.linear()));
  });
  std::printf("[ measured ] hover: position %.2f mm, attitude %.3f deg (worst after 1 s)\n", 1e3 * worst_position,
              worst_attitude / kDeg);
  EXPECT_LT(worst_position, 0.005);
  EXPECT_LT(worst_attitude, 0.5 * kDeg);
}

TEST(FlightLoop, HoldsATwentyDegreeRollWithoutTranslating) {
  Rig rig;
  Posed X_WB_goal = rig.world.body_state().X_WB;
  X_WB_goal.linear() = Eigen::AngleAxisd(20 * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix();
  FlightLoop loop(rig.world, rig.params);
  loop.hold(rig.tool_at(X_WB_goal));
  double worst_transient = 0, worst_position = 0, worst_attitude = 0;
  loop.run_for(6.0, [&](const LoopSample& s) {
    const double error = (s.X_WB.translation() - X_WB_goal.translation()).norm();
    worst_transient = std::max(worst_transient, error);
    if (s.time_s < 3.0) return;
    worst_position = std::max(worst_position, error);
    worst_attitude = std::max(worst_attitude, angle_between(s.X_WB.linear(), X_WB_goal.linear()));
  });
  // Full actuation: it rolls in place (the motors' lag lets the thrust swing a little while
  // the roll changes) and holds the roll without drifting sideways.
  std::printf("[ measured ] 20 deg roll: transient %.2f mm, held %.2f mm, attitude %.3f deg\n", 1e3 * worst_transient,
              1e3 * worst_position, worst_attitude / kDeg);
  EXPECT_LT(worst_transient, 0.02);
  EXPECT_LT(worst_position, 0.005);
  EXPECT_LT(worst_attitude, 0.5 * kDeg);
}

TEST(FlightLoop, HalfMetreStepsSettleWithoutOvershoot) {
  for (const Eigen::Vector3d& step : {Eigen::Vector3d(0.5, 0, 0), Eigen::Vector3d(0, 0.5, 0), Eigen::Vector3d(0, 0, 0.5)}) {
    Rig rig;
    Posed X_WB_goal = rig.world.body_state().X_WB;
    X_WB_goal.translation() += step;
    FlightLoop loop(rig.world, rig.params);
    loop.hold(rig.tool_at(X_WB_goal));
    double overshoot = 0, final_error = 0;
    const Eigen::Vector3d start = rig.world.body_state().X_WB.translation();
    loop.run_for(8.0, [&](const LoopSample& s) {
      const double progress = (s.X_WB.translation() - start).dot(step.normalized()) / step.norm();
      overshoot = std::max(overshoot, progress - 1.0);
      final_error = (s.X_WB.translation() - X_WB_goal.translation()).norm();
      for (double f : s.thrusts_N) ASSERT_LE(f, rig.robot.max_thrust_N + 1e-9);
    });
    std::printf("[ measured ] 0.5 m step along (%.1f %.1f %.1f): overshoot %.1f %%, error at 8 s %.2f mm\n", step.x(),
                step.y(), step.z(), 100 * overshoot, 1e3 * final_error);
    EXPECT_LT(overshoot, 0.10) << step.transpose();
    EXPECT_LT(final_error, 0.01) << step.transpose();
  }
}

// With a constant setpoint the robot's energy (kinetic + spring; gravity is compensated) can
// only fall, and the tank never drops below its minimum.
void expect_energy_never_rises(const sim::MotionCaptureParams& mocap, double tolerance) {
  Rig rig;
  rig.params.mocap = mocap;
  sim::BodyState start = rig.world.body_state();
  start.V_B << 0.3, -0.2, 0.1, 0.4, 0.2, -0.3;  // released moving, 0.2 m off the setpoint
  rig.world.reset_robot(start, rig.hover_thrusts());
  Posed X_WB_goal = start.X_WB;
  X_WB_goal.translation() += Eigen::Vector3d(0.1, -0.15, 0.05);
  X_WB_goal.linear() = geometry::exp_so3(Eigen::Vector3d(0.1, 0.05, -0.2));
  FlightLoop loop(rig.world, rig.params);
  loop.hold(rig.tool_at(X_WB_goal));
  double previous = INFINITY, worst_rise = 0, lowest_tank = INFINITY, first = NAN, last = NAN;
  // The vehicle is released with hover thrusts; the motors need a few time constants to
  // deliver the controller's first command, and until then the loop is not closed.
  const double settle_s = 4 * rig.robot.motor_time_constant_s;
  loop.run_for(5.0, [&](const LoopSample& s) {
    const double energy = s.kinetic_J + s.spring_J;
    if (std::isnan(first)) first = energy;
    if (s.time_s > settle_s) worst_rise = std::max(worst_rise, energy - previous);
    previous = last = energy;
    lowest_tank = std::min(lowest_tank, s.tank_J);
  });
  std::printf("[ measured ] constant setpoint: worst energy rise per tick %.2e J of %.3f J, tank min %.2f J\n",
              worst_rise, first, lowest_tank);
  EXPECT_LT(worst_rise, tolerance * first);
  EXPECT_LT(last, 1e-3 * first);
  EXPECT_GE(lowest_tank, rig.params.tank.min_J);
}

TEST(FlightLoop, EnergyNeverIncreasesWithAConstantSetpoint) {
  sim::MotionCaptureParams ideal;
  ideal.latency_s = 0;
  ideal.position_noise_m = ideal.attitude_noise_rad = 0;
  ideal.linear_velocity_noise_mps = ideal.angular_velocity_noise_radps = 0;
  expect_energy_never_rises(ideal, 1e-12);
  // Motion-capture noise and a 5 ms latency let a trace in.
  expect_energy_never_rises(sim::MotionCaptureParams{}, 2e-5);
}

// A setpoint that races away faster than the tank can pay for slows down instead of pulling
// the robot along with energy the loop does not have: the energy audit (kinetic + spring +
// tank, from the simulator's state) never rises above where it started.
TEST(FlightLoop, AnEmptyingTankSlowsTheSetpoint) {
  Rig rig;
  rig.params.tank.initial_J = 6.0;
  rig.params.tank.min_J = 5.0;
  const Posed X_WD0 = rig.tool_at(rig.world.body_state().X_WB);
  FlightLoop loop(rig.world, rig.params);
  const double speed = 2.0;  // m/s along x
  loop.set_setpoint([&](double tau) {
    SetpointSample s;
    s.X_WD = X_WD0;
    s.X_WD.translation().x() += speed * tau;
    s.V_D[3] = speed;
    return s;
  });
  double lowest_tank = INFINITY, E0 = NAN, worst_rise = 0, last_fraction = 1;
  loop.run_for(3.0, [&](const LoopSample& s) {
    lowest_tank = std::min(lowest_tank, s.tank_J);
    if (std::isnan(E0)) E0 = s.energy_balance_J();
    worst_rise = std::max(worst_rise, s.energy_balance_J() - E0);
    last_fraction = s.granted_fraction;
  });
  std::printf("[ measured ] racing setpoint, 1 J in the tank: τ %.3f s of 3 s, energy rise %.2e J, last share %.3f\n",
              loop.trajectory_time_s(), worst_rise, last_fraction);
  EXPECT_GE(lowest_tank, rig.params.tank.min_J - 1e-9);
  EXPECT_LT(loop.trajectory_time_s(), 1.0);  // fell far behind the 3 s of the clock
  // Following the setpoint at 2 m/s would take ½ m v² = 5 J of kinetic energy alone; the loop
  // has 1 J above T_min and can only move it around. What rises is the sampled loop's
  // integration error (200 Hz, a held wrench, motion-capture noise): a few hundredths of a joule.
  EXPECT_LT(worst_rise, 0.05);
  // The damper's dissipation refills the tank, so the setpoint creeps on, far below its speed.
  EXPECT_LT(last_fraction, 0.5);
  EXPECT_TRUE(rig.world.body_state().X_WB.matrix().allFinite());
}

TEST(FlightLoop, GainChangesArePaidByTheTank) {
  Rig rig;
  FlightLoop loop(rig.world, rig.params);
  Posed X_WD = rig.tool_at(rig.world.body_state().X_WB);
  X_WD.translation().x() += 0.2;
  loop.hold(X_WD);
  loop.run_for(0.02);
  const double before = loop.tank().energy_J();
  control::ImpedanceGains stiffer = rig.params.gains;
  stiffer.stiffness.K_t *= 4.0;
  ASSERT_TRUE(loop.set_gains(stiffer));
  // ½ (4k − k) ξ² at ξ ≈ 0.2 m, k = 25 N/m: about 1.5 J.
  EXPECT_NEAR(before - loop.tank().energy_J(), 1.5 * 25 * 0.04, 0.1);
  control::ImpedanceGains huge = rig.params.gains;
  huge.stiffness.K_t *= 1e4;
  EXPECT_FALSE(loop.set_gains(huge));
  EXPECT_EQ(loop.gains().stiffness.K_t, stiffer.stiffness.K_t);
}

// Another state source replaces motion capture: fed the truth through the hook (as a sensor
// model would be), the loop hovers and the hook sees every physics step.
TEST(FlightLoop, TakesItsStateFromAnotherSource) {
  Rig rig;
  const Posed X_WB_goal = rig.world.body_state().X_WB;
  FlightLoop loop(rig.world, rig.params);
  int steps = 0;
  std::optional<sim::BodyState> latest;
  loop.set_state_source([&](double, const sim::BodyState& truth) { ++steps, latest = truth; },
                        [&](double) { return latest; });
  loop.hold(rig.tool_at(X_WB_goal));
  double worst = 0;
  loop.run_for(2.0, [&](const LoopSample& s) {
    worst = std::max(worst, (s.X_WB.translation() - X_WB_goal.translation()).norm());
    EXPECT_TRUE(s.X_WB_measured.isApprox(s.X_WB, 1e-2)) << "the source, not motion capture";
  });
  EXPECT_EQ(steps, 2000);
  EXPECT_LT(worst, 0.002);
  EXPECT_THROW(loop.set_state_source({}, [](double) { return std::optional<sim::BodyState>(); }), std::invalid_argument);
}

TEST(FlightLoop, RejectsGainsOfAnotherRobot) {
  Rig rig;
  rig.params.gains.mass_kg = 1.0;
  EXPECT_THROW(FlightLoop(rig.world, rig.params), std::invalid_argument);
  rig.params = {};
  rig.params.gains = autonomy::free_flight_gains(rig.robot);
  rig.params.control_rate_hz = 0;
  EXPECT_THROW(FlightLoop(rig.world, rig.params), std::invalid_argument);
}

TEST(FlightLoop, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  Rig rig;
  const auto loop_with = [&](auto change) {
    return [&, change] {
      FlightLoopParams p = rig.params;
      change(p);
      FlightLoop loop(rig.world, p);
    };
  };
  FlightLoop loop(rig.world, rig.params);
  Posed nan_pose = Posed::Identity(), far = Posed::Identity(), sheared = Posed::Identity();
  nan_pose.translation().x() = kNaN;
  far.translation().x() = kHuge;
  sheared.linear()(0, 1) = 0.2;
  control::ImpedanceGains other_mass = rig.params.gains;
  other_mass.mass_kg *= 2;
  vbic::testing::expect_all_rejected({
      {"rate NaN", loop_with([&](auto& p) { p.control_rate_hz = kNaN; }), "control_rate_hz"},
      {"rate 5 Hz", loop_with([](auto& p) { p.control_rate_hz = 5; }), "control_rate_hz"},
      {"rate 1e9 Hz", loop_with([](auto& p) { p.control_rate_hz = 1e9; }), "control_rate_hz"},
      {"gains NaN", loop_with([&](auto& p) { p.gains.damping(0, 0) = kNaN; }), "damping"},
      {"tank inf", loop_with([&](auto& p) { p.tank.max_J = kInf; }), "max_J"},
      {"mocap rate 0", loop_with([](auto& p) { p.mocap.rate_hz = 0; }), "rate_hz"},
      {"gains of another robot", loop_with([&](auto& p) { p.gains = other_mass; }), "mass_kg"},
      {"empty source", [&] { loop.set_setpoint({}); }, "empty source"},
      {"start NaN", [&] { loop.set_setpoint([](double) { return SetpointSample{}; }, kNaN); }, "start_s"},
      {"hold NaN", [&] { loop.hold(nan_pose); }, "X_WD"},
      {"hold sheared", [&] { loop.hold(sheared); }, "X_WD"},
      {"set_gains of another mass", [&] { (void)loop.set_gains(other_mass); }, "mass"},
      {"empty state source", [&] { loop.set_state_source({}, {}); }, "both functions"},
      {"run NaN", [&] { loop.run_for(kNaN); }, "duration_s"},
      {"run -1", [&] { loop.run_for(-1.0); }, "duration_s"},
      {"run inf", [&] { loop.run_for(kInf); }, "duration_s"},
      {"run 1e300 s (lround overflows)", [&] { loop.run_for(kHuge); }, "1e9"},
      {"run 1e7 s (1e10 steps)", [&] { loop.run_for(1e7); }, "1e9"},
  });
  // A setpoint at infinity is refused by the controller at the first tick, not flown at.
  loop.hold(rig.tool_at(rig.world.body_state().X_WB));
  loop.set_setpoint([far](double) { return SetpointSample{far, geometry::Twistd::Zero(), 0.0}; });
  vbic::testing::expect_rejected({"a setpoint 1e300 away", [&] { loop.run_for(0.05); }, "X_WD"});
  EXPECT_NO_THROW(loop.run_for(0.0));
}

}  // namespace
}  // namespace vbic::scenario
