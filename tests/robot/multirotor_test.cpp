#include "vbic/robot/multirotor.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>

namespace vbic::robot {
namespace {

TEST(Multirotor, TiltedHexarotorMatchesThePaper) {
  const MultirotorDescription h = make_tilted_hexarotor();
  ASSERT_EQ(h.rotors.size(), 6u);
  // 0.68 m hub to hub: opposite rotors 2 × 0.34 m apart.
  EXPECT_NEAR((h.rotors[0].p_BR - h.rotors[3].p_BR).norm(), 0.68, 1e-12);
  for (std::size_t i = 0; i < 6; ++i) {
    const auto& r = h.rotors[i];
    EXPECT_NEAR(std::acos(r.n_B.z()) * 180 / std::numbers::pi, 47.0, 1e-9);  // tilted 47°
    EXPECT_NEAR(r.n_B.dot(r.p_BR.normalized()), 0.0, 1e-12);                // about the arm
    EXPECT_EQ(r.spin, i % 2 == 0 ? 1 : -1);
    const auto& next = h.rotors[(i + 1) % 6];
    EXPECT_NEAR(std::acos(r.p_BR.normalized().dot(next.p_BR.normalized())) * 180 / std::numbers::pi, 60.0, 1e-9);
    // Alternating tilt: neighbours lean to opposite sides of their arms.
    const Eigen::Vector3d side = Eigen::Vector3d::UnitZ().cross(r.p_BR.normalized());
    const Eigen::Vector3d next_side = Eigen::Vector3d::UnitZ().cross(next.p_BR.normalized());
    EXPECT_LT(r.n_B.dot(side) * next.n_B.dot(next_side), 0.0);
  }
  // k_f ω² = 12.5 N at the capped speed of the public model (784 rad/s).
  EXPECT_NEAR(std::sqrt(h.max_thrust_N / h.thrust_coefficient), 784.5, 0.5);
}

TEST(Multirotor, WrenchMapColumnsAreForceAndMomentOfEachRotor) {
  const MultirotorDescription h = make_tilted_hexarotor();
  const auto M = wrench_map(h);
  for (Eigen::Index i = 0; i < 6; ++i) {
    const auto& r = h.rotors[static_cast<std::size_t>(i)];
    EXPECT_LT((M.col(i).tail<3>() - r.n_B).norm(), 1e-15);
    EXPECT_LT((M.col(i).head<3>() - (r.p_BR.cross(r.n_B) - r.spin * h.drag_to_thrust_m * r.n_B)).norm(), 1e-15);
  }
  // The yaw moment pins the spin and tilt conventions: a rotor tilted by β about its arm has
  // (p × n)_z = −L sin β, and a counter-clockwise one (spin +1) adds −c cos β of drag; here
  // β = spin α, so both add up: M(2, i) = −spin_i (L sin α + c cos α).
  const double alpha = 47 * std::numbers::pi / 180;
  for (Eigen::Index i = 0; i < 6; ++i) {
    const int spin = h.rotors[static_cast<std::size_t>(i)].spin;
    EXPECT_NEAR(M(2, i), -spin * (0.34 * std::sin(alpha) + h.drag_to_thrust_m * std::cos(alpha)), 1e-12);
  }
  // Equal thrusts: the lateral forces and all moments cancel by symmetry; the vertical force
  // is 6 cos(tilt) per newton.
  const Eigen::Matrix<double, 6, 1> W = M * Eigen::VectorXd::Ones(6);
  EXPECT_LT(W.head<5>().norm(), 1e-12);
  EXPECT_NEAR(W[5], 6 * std::cos(47 * std::numbers::pi / 180), 1e-12);
}

TEST(Multirotor, RejectsBadDescriptions) {
  MultirotorDescription h = make_tilted_hexarotor();
  h.mass_kg = -1;
  EXPECT_THROW(h.validate(), std::invalid_argument);
  h = make_tilted_hexarotor();
  h.rotors[2].n_B = Eigen::Vector3d(0, 0, 2);
  EXPECT_THROW((void)wrench_map(h), std::invalid_argument);
  h = make_tilted_hexarotor();
  h.max_thrust_N = 0;
  EXPECT_THROW(h.validate(), std::invalid_argument);
  TiltedHexarotorParams p;
  p.tilt_deg = 95;
  EXPECT_THROW((void)make_tilted_hexarotor(p), std::invalid_argument);
}

TEST(Multirotor, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const MultirotorDescription good = make_tilted_hexarotor();
  const auto validate_with = [&](auto change) {
    return [=] {
      MultirotorDescription d = good;
      change(d);
      d.validate();
    };
  };
  const auto hexarotor_with = [](auto change) {
    return [=] {
      TiltedHexarotorParams p;
      change(p);
      (void)make_tilted_hexarotor(p);
    };
  };
  vbic::testing::expect_all_rejected({
      {"mass NaN", validate_with([](auto& d) { d.mass_kg = kNaN; }), "mass_kg"},
      {"mass 0", validate_with([](auto& d) { d.mass_kg = 0; }), "mass_kg"},
      {"inertia inf", validate_with([](auto& d) { d.inertia_B(0, 0) = kInf; }), "inertia_B"},
      {"inertia negative", validate_with([](auto& d) { d.inertia_B(2, 2) = -1; }), "inertia_B"},
      {"no rotors", validate_with([](auto& d) { d.rotors.clear(); }), "rotor"},
      {"rotor position NaN", validate_with([](auto& d) { d.rotors[3].p_BR.x() = kNaN; }), "rotor 3"},
      {"rotor axis zero", validate_with([](auto& d) { d.rotors[1].n_B.setZero(); }), "rotor 1"},
      {"spin 0", validate_with([](auto& d) { d.rotors[0].spin = 0; }), "spin"},
      {"drag NaN", validate_with([](auto& d) { d.drag_to_thrust_m = kNaN; }), "drag_to_thrust_m"},
      {"k_f inf", validate_with([](auto& d) { d.thrust_coefficient = kInf; }), "thrust_coefficient"},
      {"max thrust inf", validate_with([](auto& d) { d.max_thrust_N = kInf; }), "max_thrust_N"},
      {"min above max", validate_with([](auto& d) { d.min_thrust_N = 20; }), "min_thrust_N"},
      {"motor tau NaN", validate_with([](auto& d) { d.motor_time_constant_s = kNaN; }), "motor_time_constant_s"},
      {"tool radius 0", validate_with([](auto& d) { d.tool.tip_radius_m = 0; }), "tip_radius_m"},
      {"arm NaN", hexarotor_with([](auto& p) { p.arm_length_m = kNaN; }), "arm_length_m"},
      {"arm 0", hexarotor_with([](auto& p) { p.arm_length_m = 0; }), "arm_length_m"},
      {"tilt 90", hexarotor_with([](auto& p) { p.tilt_deg = 90; }), "tilt_deg"},
      {"tilt NaN", hexarotor_with([](auto& p) { p.tilt_deg = kNaN; }), "tilt_deg"},
      {"first arm NaN", hexarotor_with([](auto& p) { p.first_arm_deg = kNaN; }), "first_arm_deg"},
      {"first arm inf", hexarotor_with([](auto& p) { p.first_arm_deg = kInf; }), "first_arm_deg"},
      {"mass inf", hexarotor_with([](auto& p) { p.mass_kg = kInf; }), "mass_kg"},
      {"inertia NaN", hexarotor_with([](auto& p) { p.inertia_diag_kg_m2.x() = kNaN; }), "inertia_B"},
      {"tool length NaN", hexarotor_with([](auto& p) { p.tool_length_m = kNaN; }), "length_m"},
      {"wrench map of an invalid description", [] { (void)wrench_map(MultirotorDescription{}); }, "mass_kg"},
  });
}

}  // namespace
}  // namespace vbic::robot
