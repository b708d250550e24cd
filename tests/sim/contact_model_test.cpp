// The contact law as the simulated world realises it: stiffness, read-back force, friction.
#include "vbic/sim/contact_model.hpp"

#include "support/test_meshes.hpp"
#include "vbic/sim/world.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

namespace vbic::sim {
namespace {

using geometry::Posed;
using geometry::Wrenchd;

// The vehicle standing on its tool on a floor (z = 0, facing +z), the tool pointing straight
// down under the centre of mass, so the contact carries the whole weight m g and makes no
// moment; a heavy rotational inertia keeps it upright. Dropped from touching at rest, it
// rings on the contact and settles. Samples the depth from the body's own height (the tip's
// lowest point is 0.55 m below B), its vertical velocity and the contact reading.
struct Standing {
  std::vector<double> depth_m, vz_mps, reported_depth_m;
  double mass_kg = 0, step_s = 0, gravity_mps2 = 0;
};

Standing stand_on_the_tool(const ContactParameters& contact, double step_s, double duration_s) {
  robot::MultirotorDescription robot = robot::make_tilted_hexarotor();
  robot.inertia_B = Eigen::Matrix3d::Identity() * 1e4;
  WorldParams params;
  params.step_s = step_s;
  params.contact = contact;
  World world(robot, params);
  Posed X_WT = Posed::Identity();  // the wall's +x turned to +z
  X_WT.linear() = Eigen::AngleAxisd(-std::numbers::pi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  world.add_target(testing::wall_facing_plus_x(2.0, 40), X_WT);
  const double reach = robot.tool.X_BE.translation().x();  // B to the tip's lowest point
  BodyState start;
  start.X_WB.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();  // x_B down
  start.X_WB.translation() = Eigen::Vector3d(0.013, 0.017, reach);  // just touching, off the mesh's edges
  world.reset_robot(start, Eigen::VectorXd::Zero(6));               // motors off: it stands on the tool
  Standing s;
  s.mass_kg = robot.mass_kg;
  s.step_s = step_s;
  s.gravity_mps2 = params.gravity_mps2;
  const int n = static_cast<int>(std::lround(duration_s / step_s));
  for (int k = 0; k < n; ++k) {
    world.step();
    const BodyState b = world.body_state();
    s.depth_m.push_back(reach - b.X_WB.translation().z());
    s.vz_mps.push_back((b.X_WB.linear() * b.V_B.tail<3>()).z());
    s.reported_depth_m.push_back(world.contact().in_contact ? world.contact().penetration_m : 0.0);
  }
  return s;
}

// k = 2e4 N/m, c = 100 N·s/m under the vehicle's 2.5 kg: a 1.23 mm static depth, ω = 89 rad/s,
// ζ = 0.22, so it rings for a few periods and never leaves the floor (the first overshoot
// brings it back to 0.5 of the static depth).
ContactParameters floor_contact() {
  ContactParameters c;
  c.stiffness_N_per_m = 2.0e4;
  c.damping_N_s_per_m = 100.0;
  return c;
}

// Stiffness from the static depth, k = m g / depth, at the simulator's default step and a
// fine one. Measured when written: 0 relative error to 1e-9 at both.
TEST(ContactModel, TheStaticDepthUnderTheWeightGivesTheStiffness) {
  const ContactParameters c = floor_contact();
  for (double h : {1e-3, 1e-4}) {
    SCOPED_TRACE(h);
    const Standing s = stand_on_the_tool(c, h, 2.0);  // the ringing decays as exp(−c t / 2m): e⁻⁸⁰
    const double depth = s.depth_m.back();
    const double k = s.mass_kg * s.gravity_mps2 / depth;
    // 1e-4: at rest the contact's equation is k·depth = m g exactly; only rounding remains.
    EXPECT_NEAR(k, c.stiffness_N_per_m, 1e-4 * c.stiffness_N_per_m);
    EXPECT_NEAR(s.reported_depth_m.back(), depth, 1e-4 * depth) << "the reading agrees with the geometry";
    EXPECT_LT(std::abs(s.vz_mps.back()), 1e-9);
    std::printf("static, h %g s: depth %.6f mm, k %.6f N/m\n", h, 1e3 * depth, k);
    for (double d : s.depth_m) ASSERT_GT(d, 0.0) << "the premise: the tool stays on the floor";
  }
}

// Damping and stiffness from the free ringing at a fine step (0.1 ms): the logarithmic
// decrement between successive extrema of the depth about its rest value gives the decay rate
// σ = c / 2m, their spacing the damped frequency ω_d, and k = m (ω_d² + σ²). Measured when
// written: c 101.8 N·s/m (+1.8 %), k 19 959 N/m (−0.2 %).
TEST(ContactModel, TheRingingOfADropGivesTheDamping) {
  const ContactParameters c = floor_contact();
  const double h = 1e-4;
  const Standing s = stand_on_the_tool(c, h, 2.0);
  const double rest = s.depth_m.back();
  std::vector<double> t_ext, e_ext;
  for (std::size_t k = 1; k + 1 < s.depth_m.size(); ++k) {
    const double e0 = s.depth_m[k - 1] - rest, e1 = s.depth_m[k] - rest, e2 = s.depth_m[k + 1] - rest;
    if ((e1 - e0) * (e2 - e1) <= 0 && e1 != e0) {
      if (std::abs(e1) < 1e-3 * rest) break;  // the ringing has died out
      // The extremum through the three samples (a parabola).
      const double curvature = e0 - 2 * e1 + e2;
      const double shift = 0.5 * (e0 - e2) / curvature;
      t_ext.push_back((static_cast<double>(k) + 1 + shift) * h);
      e_ext.push_back(e1 - 0.25 * (e0 - e2) * shift);
    }
  }
  ASSERT_GE(e_ext.size(), 5U) << "the premise: it rings";
  // Skip the first overshoot (right after the contact closed) and average over the rest.
  double sigma = 0, omega_d = 0;
  const std::size_t pairs = e_ext.size() - 2;
  for (std::size_t i = 1; i + 1 < e_ext.size(); ++i) {
    ASSERT_LT(e_ext[i] * e_ext[i + 1], 0) << "extrema alternate";
    const double half_period = t_ext[i + 1] - t_ext[i];
    sigma += std::log(std::abs(e_ext[i] / e_ext[i + 1])) / half_period / static_cast<double>(pairs);
    omega_d += std::numbers::pi / half_period / static_cast<double>(pairs);
  }
  const double damping = 2 * s.mass_kg * sigma;
  const double stiffness = s.mass_kg * (omega_d * omega_d + sigma * sigma);
  // ODE's step is implicit in the contact (the ODE manual's ERP/CFM derivation), which adds
  // ≈ h ω²/2 = 0.4 s⁻¹ to σ = 20 s⁻¹ here, a +2 % bias; 5 % leaves room for it and still
  // fails a damping off by a tenth.
  EXPECT_NEAR(damping, c.damping_N_s_per_m, 0.05 * c.damping_N_s_per_m);
  EXPECT_NEAR(stiffness, c.stiffness_N_per_m, 0.01 * c.stiffness_N_per_m);
  std::printf("ringing: c %.4f N s/m, k %.3f N/m, %zu extrema\n", damping, stiffness, e_ext.size());
}

// At the simulator's default step (1 ms, the missions') the implicit step is no longer a small
// correction, so measure the force law itself: the contact force from the body's motion,
// F = m (v_k − v_k−1)/h + m g, regressed on the depth and its rate at the end of each step
// while it rings. Measured when written: k and c equal to the configured values to 1e-6, the
// worst residual 7e-12 N.
TEST(ContactModel, TheContactForceFollowsStiffnessAndDampingAtTheDefaultStep) {
  const ContactParameters c = floor_contact();
  const double h = 1e-3;
  const Standing s = stand_on_the_tool(c, h, 0.3);
  Eigen::MatrixXd A(static_cast<Eigen::Index>(s.depth_m.size() - 1), 2);
  Eigen::VectorXd f(A.rows());
  for (std::size_t k = 1; k < s.depth_m.size(); ++k) {
    const auto row = static_cast<Eigen::Index>(k - 1);
    A.row(row) << s.depth_m[k], (s.depth_m[k] - s.depth_m[k - 1]) / h;
    f[row] = s.mass_kg * ((s.vz_mps[k] - s.vz_mps[k - 1]) / h + s.gravity_mps2);
  }
  const Eigen::Vector2d kc = A.colPivHouseholderQr().solve(f);
  // 1e-3: the relation is exact in ODE's step; only the rounding of velocity differences
  // (~1e-16 m/s over 1e-3 s, ×2.5 kg) is left.
  EXPECT_NEAR(kc[0], c.stiffness_N_per_m, 1e-3 * c.stiffness_N_per_m);
  EXPECT_NEAR(kc[1], c.damping_N_s_per_m, 1e-3 * c.damping_N_s_per_m);
  const double residual = (A * kc - f).cwiseAbs().maxCoeff();
  EXPECT_LT(residual, 1e-3 * s.mass_kg * s.gravity_mps2) << "a spring–damper explains the force";
  std::printf("regression: k %.6f N/m, c %.6f N s/m, worst residual %.3g N\n", kc[0], kc[1], residual);
}

TEST(ContactModel, RejectsBadParameters) {
  ContactParameters c = floor_contact();
  EXPECT_THROW((void)soft_constraint(c, 0.0), std::invalid_argument);
  c.friction_coefficient = -0.1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

// The vehicle without gravity, a wall at x = 1 m facing −x, the tool (along +x_B) against it,
// pushed by a constant force at the centre of mass. Heavy rotational inertia keeps the body
// from turning about the tip, so the tests see the contact law alone.
class PressedTool : public ::testing::Test {
 protected:
  void SetUp() override {
    robot_ = robot::make_tilted_hexarotor();
    robot_.inertia_B = Eigen::Matrix3d::Identity() * 1e4;
    params_.gravity_mps2 = 0;
    params_.contact.stiffness_N_per_m = 5000;
    params_.contact.damping_N_s_per_m = 60;
    params_.contact.friction_coefficient = 0.3;
  }
  World make_world() {
    World world(robot_, params_);
    Posed X_WT = Posed::Identity();
    X_WT.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X_WT.translation() = Eigen::Vector3d(1.0, 0.0, 1.0);
    world.add_target(testing::wall_facing_plus_x(2.0, 40), X_WT);
    BodyState start;
    start.X_WB.translation() = Eigen::Vector3d(1.0 - robot_.tool.X_BE.translation().x(), 0.013, 1.0);
    world.reset_robot(start, Eigen::VectorXd::Zero(6));
    return world;
  }
  robot::MultirotorDescription robot_;
  WorldParams params_;
};

TEST_F(PressedTool, ReadsBackTheForceAndPenetratesByFOverK) {
  for (double force : {2.0, 5.0, 8.0}) {
    World world = make_world();
    Wrenchd push = Wrenchd::Zero();
    push[3] = force;
    world.set_disturbance_W(push);
    for (int k = 0; k < 3000; ++k) world.step();
    const ContactReading& c = world.contact();
    ASSERT_TRUE(c.in_contact);
    // The sensor sees the wall pushing the tool back along −x_E, within 2 % at rest.
    EXPECT_NEAR(-c.W_E[3], force, 0.02 * force);
    EXPECT_LT(c.W_E.segment<2>(4).norm(), 1e-3 * force);
    EXPECT_LT(c.W_E.head<3>().norm(), 1e-3 * force);  // through the tip: no moment about E
    EXPECT_NEAR(c.penetration_m, force / params_.contact.stiffness_N_per_m, 0.02 * force / params_.contact.stiffness_N_per_m);
    EXPECT_NEAR(c.n_W.x(), -1.0, 1e-9);
    EXPECT_LT(world.body_state().V_B.norm(), 1e-5);
  }
}

// Pressed with N = 5 N, a tangential push of 0.9 μN holds in every direction and 1.2 μN slides
// with acceleration (F_t − μN)/m in the direction of the push.
TEST_F(PressedTool, FrictionHoldsBelowMuNAndSlidesAboveInEveryDirection) {
  const double normal_N = 5.0;
  const double mu = params_.contact.friction_coefficient;
  for (double angle_deg : {0.0, 30.0, 45.0, 90.0, 135.0, 200.0}) {
    const double a = angle_deg * std::numbers::pi / 180.0;
    const Eigen::Vector3d tangent(0.0, std::cos(a), std::sin(a));
    for (double ratio : {0.9, 1.2}) {
      World world = make_world();
      Wrenchd push = Wrenchd::Zero();
      push[3] = normal_N;
      world.set_disturbance_W(push);
      for (int k = 0; k < 1000; ++k) world.step();  // settle the normal force first
      push.tail<3>() += ratio * mu * normal_N * tangent;
      world.set_disturbance_W(push);
      for (int k = 0; k < 100; ++k) world.step();
      const Eigen::Vector3d p0 = world.body_state().X_WB.translation();
      const double t0 = world.time_s();
      const Eigen::Vector3d v0 = world.body_state().X_WB.linear() * world.body_state().V_B.tail<3>();
      for (int k = 0; k < 400; ++k) world.step();
      const double dt = world.time_s() - t0;
      const Eigen::Vector3d moved = world.body_state().X_WB.translation() - p0;
      const Eigen::Vector3d tangential = moved - moved.x() * Eigen::Vector3d::UnitX();
      ASSERT_TRUE(world.contact().in_contact);
      if (ratio < 1.0) {
        EXPECT_LT(tangential.norm(), 1e-5) << angle_deg << "°: stuck below μN";
      } else {
        const double expected_a = (ratio - 1.0) * mu * normal_N / robot_.mass_kg;
        const double expected = v0.dot(tangent) * dt + 0.5 * expected_a * dt * dt;
        EXPECT_NEAR(tangential.dot(tangent), expected, 0.05 * expected) << angle_deg << "°";
        EXPECT_LT((tangential - tangential.dot(tangent) * tangent).norm(), 0.01 * expected) << angle_deg << "°";
      }
    }
  }
}

// An open panel is solid from both sides: the wall pressed from its back, or wound the other way
// round and pressed from its front, reads the same force and depth as pressed from its front,
// and the normal points against the tool. (ODE alone let the tip through its back.)
TEST_F(PressedTool, AnOpenPanelIsSolidFromBothSides) {
  const double force = 5.0;
  auto press = [&](const io::TriangleMesh& wall, double turn_rad) {
    World world(robot_, params_);
    Posed X_WT = Posed::Identity();
    X_WT.linear() = Eigen::AngleAxisd(turn_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X_WT.translation() = Eigen::Vector3d(1.0, 0.0, 1.0);
    world.add_target(wall, X_WT);
    BodyState start;
    start.X_WB.translation() = Eigen::Vector3d(1.0 - robot_.tool.X_BE.translation().x(), 0.013, 1.0);
    world.reset_robot(start, Eigen::VectorXd::Zero(6));
    Wrenchd push = Wrenchd::Zero();
    push[3] = force;
    world.set_disturbance_W(push);
    for (int k = 0; k < 3000; ++k) world.step();
    return std::pair(world.contact(), world.body_state().X_WB.translation().x());
  };
  io::TriangleMesh reversed = testing::wall_facing_plus_x(2.0, 40);
  for (Eigen::Vector3i& t : reversed.triangles) std::swap(t[1], t[2]);
  const auto [front, x_front] = press(testing::wall_facing_plus_x(2.0, 40), std::numbers::pi);
  const auto [back, x_back] = press(testing::wall_facing_plus_x(2.0, 40), 0.0);  // its back towards the tool
  const auto [twin, x_twin] = press(reversed, std::numbers::pi);
  ASSERT_TRUE(front.in_contact);
  for (const auto& [c, x] : {std::pair(back, x_back), std::pair(twin, x_twin)}) {
    ASSERT_TRUE(c.in_contact);
    EXPECT_NEAR(-c.W_E[3], force, 0.02 * force);
    EXPECT_NEAR(c.penetration_m, front.penetration_m, 1e-9);
    EXPECT_NEAR(c.n_W.x(), -1.0, 1e-9);
    EXPECT_NEAR(x, x_front, 1e-9);
  }
}

TEST(ContactModel, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const auto with = [](auto change) {
    ContactParameters c;
    change(c);
    return c;
  };
  const ContactParameters good;
  vbic::testing::expect_all_rejected({
      {"stiffness NaN", [&] { with([&](auto& c) { c.stiffness_N_per_m = kNaN; }).validate(); }, "stiffness_N_per_m"},
      {"stiffness inf", [&] { with([&](auto& c) { c.stiffness_N_per_m = kInf; }).validate(); }, "stiffness_N_per_m"},
      {"stiffness 0", [&] { with([](auto& c) { c.stiffness_N_per_m = 0; }).validate(); }, "stiffness_N_per_m"},
      {"damping -1", [&] { with([](auto& c) { c.damping_N_s_per_m = -1; }).validate(); }, "damping_N_s_per_m"},
      {"damping inf", [&] { with([&](auto& c) { c.damping_N_s_per_m = kInf; }).validate(); }, "damping_N_s_per_m"},
      {"friction NaN", [&] { with([&](auto& c) { c.friction_coefficient = kNaN; }).validate(); }, "friction_coefficient"},
      {"step NaN", [&] { (void)soft_constraint(good, kNaN); }, "step_s"},
      {"step inf", [&] { (void)soft_constraint(good, kInf); }, "step_s"},
      {"step -1", [&] { (void)soft_constraint(good, -1.0); }, "step_s"},
      {"h k overflows", [&] { (void)soft_constraint(with([](auto& c) { c.stiffness_N_per_m = 1e308; }), 10.0); }, "overflow"},
      {"h k + c underflows", [&] { (void)soft_constraint(with([](auto& c) { c.stiffness_N_per_m = 1e-10; c.damping_N_s_per_m = 0; }), 1e-310); }, "overflow"},
  });
}

}  // namespace
}  // namespace vbic::sim
