// The closed loop in contact (issue 4's evidence): pressing, sliding with friction, and what
// happens when the surface ends, retreats or pushes back.
#include "vbic/scenario/flight_loop.hpp"

#include "support/test_meshes.hpp"
#include "vbic/autonomy/default_gains.hpp"
#include "vbic/autonomy/setpoint_ramp.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <cmath>
#include <cstdio>
#include <numbers>

namespace vbic::scenario {
namespace {

using geometry::Posed;
using geometry::Twistd;

constexpr double kWallX = 1.0;        // the wall is the plane x_W = 1, facing −x
constexpr double kHeight = 1.5;
constexpr double kStiffness = 1.0e4;  // environment stiffness (N/m) at the tip

// The wall, 1 m wide (y) and 1 m high (z) around (kWallX, 0, kHeight).
io::TriangleMesh wall() {
  return testing::grid_mesh(0.5, 0.5, 20, 20, [](double u, double v) { return Eigen::Vector3d(kWallX, u, kHeight + v); });
}

// A half-cylinder panel, axis vertical through (c, 0), radius r, convex side towards −x.
constexpr double kCylinderCentreX = 1.3, kRadius = 0.3;
io::TriangleMesh half_cylinder() {
  return testing::grid_mesh(std::numbers::pi / 2, 0.4, 180, 16, [](double phi, double v) {
    return Eigen::Vector3d(kCylinderCentreX - kRadius * std::cos(phi), kRadius * std::sin(phi), kHeight + v);
  });
}

struct ContactRig {
  robot::MultirotorDescription robot = robot::make_tilted_hexarotor();
  sim::WorldParams world_params;
  std::unique_ptr<sim::World> world;
  FlightLoopParams params;

  explicit ContactRig(const io::TriangleMesh& target, double standoff_m = 0.08) {
    world_params.contact.stiffness_N_per_m = kStiffness;
    world_params.contact.damping_N_s_per_m = 50;
    world_params.contact.friction_coefficient = 0.3;
    world = std::make_unique<sim::World>(robot, world_params);
    world->add_target(target, Posed::Identity());
    sim::BodyState start;
    start.X_WB.translation() = Eigen::Vector3d(kWallX - standoff_m - robot.tool.X_BE.translation().x(), 0, kHeight);
    geometry::Wrenchd W = geometry::Wrenchd::Zero();
    W[5] = robot.mass_kg * world_params.gravity_mps2;
    world->reset_robot(start, Eigen::MatrixXd(robot::wrench_map(robot)).fullPivLu().solve(W));
    params.gains = autonomy::interaction_gains(robot);
  }
  double k_normal() const { return params.gains.stiffness.K_t(0, 0); }
};

// Moves D from where the tool is to X_WD at 5 cm/s (the tool meets the surface at a speed
// the contact takes: a step would drive the 5 mm tip through a 10⁴ N/m surface) and waits.
void approach(FlightLoop& loop, const Posed& X_WD) {
  const autonomy::SetpointRamp ramp = autonomy::make_setpoint_ramp(loop.last().X_WE, X_WD, 0.05, 0.3);
  loop.set_setpoint(ramp.source);
  loop.run_for(ramp.duration_s + 3.0);
}

// The normal force the surface exerts on the tool (N, ≥ 0 while pressing).
double normal_force(const sim::World& world) {
  const sim::ContactReading& c = world.contact();
  return c.in_contact ? c.f_W.dot(c.n_W) : 0.0;
}

// D on the wall at (y, z) pressing f_d into it: x_D = +x_W, δ_off = f_d / K_t,x (eqs. (7), (8)).
Posed pressing_pose(double y, double f_d, double k_normal) {
  Posed X_WD = Posed::Identity();
  X_WD.translation() = Eigen::Vector3d(kWallX + f_d / k_normal, y, kHeight);
  return X_WD;
}

TEST(FlightLoopContact, PressingOnAWallGivesTheDesiredStaticForce) {
  for (double f_d : {2.0, 5.0, 8.0}) {
    ContactRig rig(wall());
    FlightLoop loop(*rig.world, rig.params);
    loop.run_for(0.1);
    approach(loop, pressing_pose(0, f_d, rig.k_normal()));
    double sum = 0;
    int n = 0;
    loop.run_for(1.0, [&](const LoopSample&) {
      sum += normal_force(*rig.world);
      ++n;
    });
    // Against a wall of stiffness k_e the spring gives f_d k_e / (K + k_e): 0.6 % short here.
    const double mean = sum / n;
    std::printf("[ measured ] pressing f_d = %.0f N: static force %.3f N (%.2f %%)\n", f_d, mean, 100 * (mean - f_d) / f_d);
    EXPECT_NEAR(mean, f_d, 0.03 * f_d) << "f_d = " << f_d;
    EXPECT_NEAR(mean, f_d * kStiffness / (kStiffness + rig.k_normal()), 0.01 * f_d) << "f_d = " << f_d;
  }
}

// D sliding along the wall from y0 over `length` at `speed`, pressing f_d.
SetpointSource wall_slide(double y0, double length, double speed, double f_d, double k_normal) {
  return [=](double tau) {
    SetpointSample s;
    s.X_WD = pressing_pose(y0 + std::min(speed * tau, length), f_d, k_normal);
    s.V_D[4] = speed * tau < length ? speed : 0.0;
    s.desired_force_N = f_d;
    return s;
  };
}

struct SlideStats {
  int ticks = 0, in_contact = 0;
  double force_sq = 0, path_sq = 0, worst_path = 0;
  void add(bool contact, double force_error, double path_error) {
    ++ticks;
    in_contact += contact;
    force_sq += force_error * force_error;
    path_sq += path_error * path_error;
    worst_path = std::max(worst_path, path_error);
  }
  double force_rms() const { return std::sqrt(force_sq / ticks); }
  void report(const char* what) const {
    std::printf("[ measured ] %s: contact %d/%d ticks, normal force RMS error %.3f N, tangential path error RMS %.2f mm, max %.2f mm\n",
                what, in_contact, ticks, force_rms(), 1e3 * path_rms(), 1e3 * worst_path);
  }
  double path_rms() const { return std::sqrt(path_sq / ticks); }
};

TEST(FlightLoopContact, SlidesAlongAWallAtFiveCentimetresPerSecond) {
  const double f_d = 5.0, speed = 0.05, length = 0.3;
  ContactRig rig(wall());
  FlightLoop loop(*rig.world, rig.params);
  const double y0 = -length / 2;
  loop.run_for(0.1);
  approach(loop, pressing_pose(y0, f_d, rig.k_normal()));
  loop.set_setpoint(wall_slide(y0, length, speed, f_d, rig.k_normal()));
  SlideStats stats;
  loop.run_for(length / speed, [&](const LoopSample& s) {
    // Tangential path error: E against D within the wall's plane.
    const Eigen::Vector3d e = s.X_WE.translation() - s.X_WD.translation();
    stats.add(s.in_contact, normal_force(*rig.world) - f_d, std::hypot(e.y(), e.z()));
  });
  stats.report("wall slide");
  EXPECT_EQ(stats.in_contact, stats.ticks);
  EXPECT_LT(stats.force_rms(), 0.25);
  EXPECT_LT(stats.worst_path, 0.01);
  EXPECT_GE(loop.tank().energy_J(), rig.params.tank.min_J);
}

// The force loop (control/force_feedback.hpp) on a wall with a steady 2 N push into it at the
// centre of mass (a mean wind) and a noisy, biased, filtered force sensor: eq. (7) alone presses
// f_d + 2 N; the loop, reading the sensor only, brings the true force to f_d (up to the sensor's
// bias, which it cannot know). The energy audit stays closed with the loop on: kinetic + spring
// (towards the moved setpoint) + tank + spilled − the environment's work drifts no more than
// with the loop off, and the tank stays above its minimum.
TEST(FlightLoopContact, TheForceLoopRejectsASteadyPushAndStaysPassive) {
  const double f_d = 5.0, push = 2.0;
  double error_off = 0, drift_off = 0;
  for (const bool feedback : {false, true}) {
    ContactRig rig(wall());
    rig.world_params.wind.mean_force_W = Eigen::Vector3d(push, 0, 0);  // into the wall (+x)
    rig.world = std::make_unique<sim::World>(rig.robot, rig.world_params);
    rig.world->add_target(wall(), Posed::Identity());
    sim::BodyState start;
    start.X_WB.translation() = Eigen::Vector3d(kWallX - 0.08 - rig.robot.tool.X_BE.translation().x(), 0, kHeight);
    geometry::Wrenchd W = geometry::Wrenchd::Zero();
    W[5] = rig.robot.mass_kg * rig.world_params.gravity_mps2;
    rig.world->reset_robot(start, Eigen::MatrixXd(robot::wrench_map(rig.robot)).fullPivLu().solve(W));
    rig.params.force_feedback.enabled = feedback;
    rig.params.force_sensor.noise_std_N = 0.05;
    rig.params.force_sensor.bias_std_N = 0.02;
    rig.params.force_sensor.bandwidth_hz = 100;
    FlightLoop loop(*rig.world, rig.params);
    loop.run_for(0.1);
    approach(loop, pressing_pose(0, f_d, rig.k_normal()));
    const Posed X_WD = pressing_pose(0, f_d, rig.k_normal());
    loop.set_setpoint([X_WD, f_d](double) { return SetpointSample{X_WD, Twistd::Zero(), f_d, true}; });
    const double balance0 = loop.last().energy_balance_J();
    double drift = 0;
    loop.run_for(4.0, [&](const LoopSample& s) {
      drift = std::max(drift, std::abs(s.energy_balance_J() - balance0));
      EXPECT_GE(s.tank_J, rig.params.tank.min_J);
    });
    double tail = 0;
    int m = 0;
    loop.run_for(1.0, [&](const LoopSample& s) {
      drift = std::max(drift, std::abs(s.energy_balance_J() - balance0));
      tail += normal_force(*rig.world);
      ++m;
    });
    const double error = tail / m - f_d;
    // What the loop cannot remove: the sensor's bias along the tool (E's x is +x_W here); the
    // sensor is seeded, so the same params draw the same bias.
    const double bias = -sim::ForceSensor(rig.params.force_sensor).bias_N().x();
    std::printf("[ measured ] steady %.0f N push, force loop %s: mean force error %+.3f N (sensor bias %+.3f N), "
                "energy audit drift %.4f J, correction %+.3f N\n", push, feedback ? "on " : "off", error, bias, drift,
                loop.last().force_correction_N);
    if (!feedback) {
      error_off = error;
      drift_off = drift;
      EXPECT_NEAR(error, push, 0.1 * push);
    } else {
      EXPECT_NEAR(error, -bias, 0.02);
      EXPECT_NEAR(loop.last().force_correction_N, -push, 0.1 * push);
      EXPECT_LT(drift, std::max(0.05, 2 * drift_off));
    }
  }
  EXPECT_GT(error_off, 1.5);
}

// A tank too small for the slide: the setpoint stops where the tank runs dry, the tank never
// goes below its minimum, and the force never exceeds f_d by more than the spring's share of
// the energy left (½ K Δδ² ≤ E above T_min, so Δf ≤ √(2 K E)).
TEST(FlightLoopContact, ATankTooSmallForTheSlideStopsItWithoutPressingHarder) {
  const double f_d = 5.0, speed = 0.05, length = 0.3;
  ContactRig rig(wall());
  rig.params.tank.initial_J = 5.3;
  rig.params.tank.min_J = 5.0;
  FlightLoop loop(*rig.world, rig.params);
  const double y0 = -length / 2;
  loop.run_for(0.1);
  approach(loop, pressing_pose(y0, f_d, rig.k_normal()));
  const double available_J = loop.tank().energy_J() - rig.params.tank.min_J + rig.world->kinetic_energy_J();
  loop.set_setpoint(wall_slide(y0, length, speed, f_d, rig.k_normal()));
  double peak = 0, lowest_tank = INFINITY, last_fraction = 1;
  int in_contact = 0, ticks = 0;
  loop.run_for(length / speed, [&](const LoopSample& s) {
    peak = std::max(peak, normal_force(*rig.world));
    lowest_tank = std::min(lowest_tank, s.tank_J);
    last_fraction = s.granted_fraction;
    in_contact += s.in_contact;
    ++ticks;
  });
  const double bound = f_d + std::sqrt(2 * rig.k_normal() * available_J);
  std::printf("[ measured ] %.3f J left for a %.0f cm slide: reached %.1f cm in its %.0f s, last speed share %.2f, peak "
              "force %.3f N (bound %.3f N), contact %d/%d\n", available_J, 100 * length,
              100 * speed * loop.trajectory_time_s(), length / speed, last_fraction, peak, bound, in_contact, ticks);
  // Friction takes μ f_d v = 75 mW: the slide goes on only as fast as the damper's dissipation
  // refills the tank.
  EXPECT_LT(speed * loop.trajectory_time_s(), 0.8 * length) << "the slide must have been slowed";
  EXPECT_LT(last_fraction, 0.1) << "to a near stop";
  EXPECT_GE(lowest_tank, rig.params.tank.min_J - 1e-9);
  EXPECT_LE(peak, bound);
  EXPECT_EQ(in_contact, ticks) << "it stops pressing where it is, it does not let go";
}

// Around the half-cylinder the desired frame turns with the normal: x_D = −n̂ (Sec. II-D, R_D).
TEST(FlightLoopContact, SlidesAroundAHalfCylinderAtFiveCentimetresPerSecond) {
  const double f_d = 5.0, speed = 0.05, phi_end = 35.0 * std::numbers::pi / 180.0;
  ContactRig rig(half_cylinder());
  FlightLoop loop(*rig.world, rig.params);
  const double delta = f_d / rig.k_normal();
  auto pose_at = [&](double phi) {
    const Eigen::Vector3d n(-std::cos(phi), std::sin(phi), 0.0);  // outward normal
    const Eigen::Vector3d p(kCylinderCentreX - kRadius * std::cos(phi), kRadius * std::sin(phi), kHeight);
    Posed X_WD = Posed::Identity();
    X_WD.linear() = Eigen::AngleAxisd(-phi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X_WD.translation() = p - delta * n;
    return X_WD;
  };
  const double phi0 = -phi_end, phi_rate = speed / kRadius;
  loop.run_for(0.1);
  approach(loop, pose_at(phi0));
  const double duration = 2 * phi_end / phi_rate;
  loop.set_setpoint([&](double tau) {
    SetpointSample s;
    const bool moving = tau < duration;
    s.X_WD = pose_at(phi0 + phi_rate * std::min(tau, duration));
    if (moving) {
      s.V_D[2] = -phi_rate;                     // turning about z_D with the normal
      s.V_D[4] = (kRadius - delta) * phi_rate;  // D's origin runs on the radius r − δ
    }
    s.desired_force_N = f_d;
    return s;
  });
  SlideStats stats;
  loop.run_for(duration, [&](const LoopSample& s) {
    // Tangential error: E's offset from D off the normal line through D.
    const Eigen::Vector3d e = s.X_WD.linear().transpose() * (s.X_WE.translation() - s.X_WD.translation());
    stats.add(s.in_contact, normal_force(*rig.world) - f_d, std::hypot(e.y(), e.z()));
  });
  stats.report("half-cylinder slide");
  EXPECT_EQ(stats.in_contact, stats.ticks);
  EXPECT_LT(stats.force_rms(), 0.25);
  EXPECT_LT(stats.worst_path, 0.01);
}

// Thrusts within limits, finite state, and the vehicle within `radius` of D the whole time.
void expect_bounded(const ContactRig& rig, const LoopSample& s, const Posed& X_WD, double radius) {
  ASSERT_TRUE(s.X_WB.matrix().allFinite());
  ASSERT_TRUE(s.thrusts_N.allFinite());
  ASSERT_LE(s.thrusts_N.maxCoeff(), rig.robot.max_thrust_N + 1e-9);
  ASSERT_GE(s.thrusts_N.minCoeff(), rig.robot.min_thrust_N - 1e-9);
  ASSERT_LT((s.X_WE.translation() - X_WD.translation()).norm(), radius);
  ASSERT_GE(s.tank_J, 5.0 - 1e-9);
}

TEST(FlightLoopContact, StaysBoundedWhenTheSurfaceEnds) {
  ContactRig rig(wall());
  FlightLoop loop(*rig.world, rig.params);
  const double f_d = 5.0, speed = 0.05;
  loop.run_for(0.1);
  approach(loop, pressing_pose(0.35, f_d, rig.k_normal()));
  loop.set_setpoint([&](double tau) {  // slides off the wall's edge at y = 0.5
    SetpointSample s;
    s.X_WD = pressing_pose(0.35 + speed * std::min(tau, 6.0), f_d, rig.k_normal());
    s.V_D[4] = tau < 6.0 ? speed : 0.0;
    return s;
  });
  bool lost_contact = false;
  loop.run_for(10.0, [&](const LoopSample& s) {
    lost_contact = lost_contact || !s.in_contact;
    expect_bounded(rig, s, s.X_WD, 0.2);
  });
  EXPECT_TRUE(lost_contact);
  // Past the edge the tool settles on D, δ_off beyond where the wall was.
  EXPECT_LT((loop.last().X_WE.translation() - loop.last().X_WD.translation()).norm(), 0.01);
}

TEST(FlightLoopContact, StaysBoundedWhenTheSurfaceIsPulledAwayOrPushesBack) {
  for (double target_speed : {0.3, -0.1}) {  // + pulled away from the robot, − pushing back 0.1 m
    ContactRig rig(wall());
    FlightLoop loop(*rig.world, rig.params);
    const Posed X_WD = pressing_pose(0, 5.0, rig.k_normal());
    loop.run_for(0.1);
    approach(loop, X_WD);
    Twistd V_T = Twistd::Zero();
    V_T[3] = target_speed;
    rig.world->set_target_motion(0, Posed::Identity(), V_T);
    double peak_force = 0;
    loop.run_for(1.0, [&](const LoopSample& s) {
      expect_bounded(rig, s, X_WD, 0.3);
      peak_force = std::max(peak_force, normal_force(*rig.world));
    });
    rig.world->set_target_motion(0, rig.world->target_pose(0));  // stops where it is
    loop.run_for(3.0, [&](const LoopSample& s) { expect_bounded(rig, s, X_WD, 0.3); });
    if (target_speed > 0) {
      EXPECT_FALSE(loop.last().in_contact) << "the wall left";
    } else {
      // Pushed back 0.1 m, the tool yields like the spring, K (δ + 0.1), within the thrust
      // envelope (about 13 N sideways for this layout).
      EXPECT_NEAR(normal_force(*rig.world), rig.k_normal() * (5.0 / rig.k_normal() + 0.1), 0.5);
      // While it moves, the contact's damping (50 N·s/m at 0.1 m/s) and the vehicle's inertia add
      // a few newtons; no runaway.
      EXPECT_LT(peak_force, 20.0);
    }
  }
}

}  // namespace
}  // namespace vbic::scenario
