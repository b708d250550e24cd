// The control law closed around a free rigid body (the hexarotor's body, wrench applied
// directly): passivity with a constant setpoint, convergence, and the tank port's power.
#include "vbic/control/impedance_controller.hpp"

#include "support/rigid_body.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <random>

namespace vbic::control {
namespace {

using geometry::Posed;
using geometry::Twistd;
using geometry::Wrenchd;

using Body = testing::RigidBody;

ImpedanceGains gains() {
  ImpedanceGains g;
  g.stiffness = SpringStiffness::diagonal({300, 150, 150}, {6, 6, 3});
  g.damping.diagonal() << 1.5, 1.5, 1.0, 25, 25, 25;
  g.mass_kg = 2.5;
  g.X_BE = geometry::make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.55, 0, 0));  // a boom along x
  return g;
}

void rk4(const Body& body, const ImpedanceGains& g, const Posed& X_WD, Posed& X, Twistd& V, double dt) {
  body.rk4(0.0, dt, X, V, [&](double, const Posed& Xs, const Twistd& Vs) {
    return impedance_wrench(Xs, Vs, X_WD, Twistd::Zero(), g).W_B;
  });
}

TEST(ImpedanceController, ClosedLoopEnergyNeverIncreasesWithAConstantSetpoint) {
  const Body body;
  const ImpedanceGains g = gains();
  std::mt19937_64 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 4; ++trial) {
    const Posed X_WD = geometry::make_pose(Eigen::Matrix3d(Eigen::AngleAxisd(0.3 * n(rng), Eigen::Vector3d::UnitZ())),
                                           Eigen::Vector3d(1.0, 0.5, 1.5));
    Posed X = X_WD * geometry::exp_se3(Twistd((Twistd() << 0.3 * n(rng), 0.3 * n(rng), 0.3 * n(rng), 0.2 * n(rng),
                                               0.2 * n(rng), 0.2 * n(rng)).finished())) * geometry::inverse(g.X_BE);
    Twistd V;
    for (int i = 0; i < 6; ++i) V[i] = 0.5 * n(rng);
    const double dt = 1e-3;
    double H = body.kinetic(V) + impedance_wrench(X, V, X_WD, Twistd::Zero(), g).spring_energy_J;
    const double H0 = H;
    for (int k = 0; k < 30000; ++k) {
      rk4(body, g, X_WD, X, V, dt);
      const double H_next = body.kinetic(V) + impedance_wrench(X, V, X_WD, Twistd::Zero(), g).spring_energy_J;
      ASSERT_LE(H_next, H + 1e-9 * H0) << "energy rose at step " << k << " of trial " << trial;
      H = H_next;
    }
    // Passive and damped: it comes to rest with E at D, holding its weight.
    const ImpedanceCommand c = impedance_wrench(X, V, X_WD, Twistd::Zero(), g);
    EXPECT_LT(H, 1e-6 * H0) << "trial " << trial;
    EXPECT_LT(geometry::log_se3(c.X_DE).norm(), 1e-3) << "trial " << trial;
  }
}

TEST(ImpedanceController, AtTheSetpointOnlyGravityIsCompensated) {
  const ImpedanceGains g = gains();
  const Posed X_WD = geometry::make_pose(Eigen::Matrix3d(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX())),
                                         Eigen::Vector3d(0, 0, 1));
  const Posed X_WB = X_WD * geometry::inverse(g.X_BE);
  const ImpedanceCommand c = impedance_wrench(X_WB, Twistd::Zero(), X_WD, Twistd::Zero(), g);
  EXPECT_LT(c.W_spring_B.norm(), 1e-9);
  EXPECT_NEAR(c.W_B.tail<3>().norm(), 2.5 * 9.81, 1e-9);
  EXPECT_LT((X_WB.linear() * c.W_B.tail<3>() - Eigen::Vector3d(0, 0, 2.5 * 9.81)).norm(), 1e-9);
}

TEST(ImpedanceController, SetpointPowerIsTheSpringEnergyRateDueToTheSetpoint) {
  const ImpedanceGains g = gains();
  std::mt19937_64 rng(6);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Twistd a, b, V_D;
    for (int i = 0; i < 6; ++i) { a[i] = 0.4 * n(rng); b[i] = 0.4 * n(rng); V_D[i] = n(rng); }
    const Posed X_WB = geometry::exp_se3(a), X_WD = geometry::exp_se3(b);
    const ImpedanceCommand c = impedance_wrench(X_WB, Twistd::Zero(), X_WD, V_D, g);
    const double h = 1e-6;
    const auto V_at = [&](double s) {
      return impedance_wrench(X_WB, Twistd::Zero(), X_WD * geometry::exp_se3(Twistd(s * V_D)), Twistd::Zero(), g)
          .spring_energy_J;
    };
    EXPECT_NEAR(c.setpoint_power_W, (V_at(h) - V_at(-h)) / (2 * h), 1e-5 * (1 + std::abs(c.setpoint_power_W)));
  }
}

TEST(ImpedanceController, RejectsBadInput) {
  ImpedanceGains g = gains();
  g.mass_kg = 0;
  EXPECT_THROW((void)impedance_wrench(Posed::Identity(), Twistd::Zero(), Posed::Identity(), Twistd::Zero(), g),
               std::invalid_argument);
  g = gains();
  g.damping(0, 0) = -1;
  EXPECT_THROW((void)impedance_wrench(Posed::Identity(), Twistd::Zero(), Posed::Identity(), Twistd::Zero(), g),
               std::invalid_argument);
  EXPECT_THROW((void)impedance_wrench(Posed::Identity(), Twistd::Constant(std::nan("")), Posed::Identity(),
                                      Twistd::Zero(), gains()),
               std::invalid_argument);
}

}  // namespace
}  // namespace vbic::control

namespace vbic::control {
namespace {

TEST(ImpedanceController, DampingRelativeToAMovingSetpointVanishesWhenFollowingIt) {
  ImpedanceGains g = gains();
  g.damp_relative_to_setpoint = true;
  const Posed X_WD = geometry::make_pose(Eigen::Matrix3d(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY())),
                                         Eigen::Vector3d(0.2, 0.1, 1.0));
  const Posed X_WB = X_WD * geometry::inverse(g.X_BE);
  const Twistd V_D = (Twistd() << 0.1, -0.2, 0.05, 0.3, 0.0, -0.1).finished();
  // The body moving rigidly with D has V_B = Ad_{X_BD} V_D.
  const Twistd V_B = geometry::change_twist_frame(Posed(geometry::inverse(X_WB) * X_WD), V_D);
  const ImpedanceCommand c = impedance_wrench(X_WB, V_B, X_WD, V_D, g);
  EXPECT_LT(c.W_damping_B.norm(), 1e-12);
  EXPECT_NEAR(c.dissipated_W, 0.0, 1e-12);
  g.damp_relative_to_setpoint = false;
  EXPECT_GT(impedance_wrench(X_WB, V_B, X_WD, V_D, g).dissipated_W, 0.0);
}

TEST(ImpedanceController, RejectsPosesThatAreNotRigid) {
  Posed bad = Posed::Identity();
  bad.linear()(0, 0) = 1.1;
  EXPECT_THROW((void)impedance_wrench(bad, Twistd::Zero(), Posed::Identity(), Twistd::Zero(), gains()),
               std::invalid_argument);
}

TEST(SpatialSpringPrecision, SmallRotationsKeepTheirEnergy) {
  const SpringStiffness k = SpringStiffness::diagonal({0, 0, 0}, {4, 3, 2});
  const Eigen::Vector3d theta(1e-6, -2e-6, 0.5e-6);
  const Posed X = geometry::make_pose(geometry::exp_so3(theta), Eigen::Vector3d::Zero());
  EXPECT_NEAR(spring_energy(X, k) / (0.5 * theta.dot(k.K_o * theta)), 1.0, 1e-9);
}

TEST(ImpedanceController, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const Posed I = Posed::Identity();
  const Twistd zero = Twistd::Zero();
  const auto at = [](double x) {
    Posed X = Posed::Identity();
    X.translation().x() = x;
    return X;
  };
  const auto gains_with = [](auto change) {
    ImpedanceGains g = gains();
    change(g);
    return g;
  };
  const auto call = [&](const Posed& X_WB, const Twistd& V_B, const Posed& X_WD, const Twistd& V_D,
                        const ImpedanceGains& g) { return [=] { (void)impedance_wrench(X_WB, V_B, X_WD, V_D, g); }; };
  vbic::testing::expect_all_rejected({
      {"mass NaN", call(I, zero, I, zero, gains_with([](auto& g) { g.mass_kg = kNaN; })), "mass_kg"},
      {"gravity inf", call(I, zero, I, zero, gains_with([](auto& g) { g.gravity_mps2 = kInf; })), "gravity"},
      {"damping NaN", call(I, zero, I, zero, gains_with([](auto& g) { g.damping(2, 2) = kNaN; })), "damping"},
      {"stiffness NaN", call(I, zero, I, zero, gains_with([](auto& g) { g.stiffness.K_t(0, 0) = kNaN; })), "K_t"},
      {"X_BE NaN", call(I, zero, I, zero, gains_with([](auto& g) { g.X_BE.translation().z() = kNaN; })), "X_BE"},
      {"X_WB NaN", call(at(kNaN), zero, I, zero, gains()), "finite"},
      {"X_WD inf", call(I, zero, at(kInf), zero, gains()), "finite"},
      {"V_B NaN", call(I, Twistd::Constant(kNaN), I, zero, gains()), "finite"},
      {"V_D inf", call(I, zero, I, Twistd::Constant(kInf), gains()), "finite"},
      {"X_WB 1e300 away", call(at(kHuge), zero, I, zero, gains()), "X_WB"},
      {"X_WD 1e300 away", call(I, zero, at(-kHuge), zero, gains()), "X_WD"},
      {"V_B 1e300", call(I, Twistd::Constant(kHuge), I, zero, gains()), "not finite"},
      {"stiffness 1e300", call(at(1e5), zero, I, zero, gains_with([](auto& g) {
                             g.stiffness = SpringStiffness::diagonal(Eigen::Vector3d::Constant(kHuge), {1, 1, 1});
                           })), "not finite"},
  });
}

}  // namespace
}  // namespace vbic::control
