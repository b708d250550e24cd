// The tank pays for every port (issue 13): the impedance law with the damper relative to a
// moving setpoint, closed around an independently integrated rigid body at a sampled control
// rate. Kinetic + spring + tank energy must stay what it was (there is no environment here),
// and a tank that cannot pay must stop the setpoint instead of injecting energy.
#include "vbic/control/tank_limited_impedance.hpp"

#include "support/rigid_body.hpp"

#include "support/contact_gains.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vbic::control {
namespace {

using geometry::Posed;
using geometry::Twistd;

ImpedanceGains relative_damper_gains() { return testing::contact_like_gains(); }

// D swings back and forth along a screw motion: X_WD(τ) = X_0 exp(A sin(ω τ) ξ).
struct SwingingSetpoint {
  Posed X_0 = geometry::make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 0, 1.5));
  Twistd xi = (Twistd() << 0.5, 0.2, 1.0, 1.0, 0.6, -0.3).finished();
  double amplitude = 0.15, omega = 3.0;
  [[nodiscard]] Posed X_WD(double tau) const { return X_0 * geometry::exp_se3(Twistd(amplitude * std::sin(omega * tau) * xi)); }
  [[nodiscard]] Twistd V_D(double tau) const { return amplitude * omega * std::cos(omega * tau) * xi; }
};

struct EnergyRun {
  double worst_rise_J = 0;        // max over t of H(t) − H(0), H = kinetic + spring + tank
  double worst_drift_J = 0;       // max over t of |H(t) − H(0)|
  double unpaid_rise_J = 0;       // the same rise if the tank had paid for the spring's port only
  double lowest_tank_J = INFINITY;
  double reference_port_J = 0;    // Σ |power the damper's moving reference put in| dt
  double final_tau = 0;           // trajectory time reached
};

// 1 kHz control, the wrench held over ten RK4 sub-steps of the body.
EnergyRun run(const EnergyTankParams& tank_params, double duration_s, double dt = 1e-3) {
  const testing::RigidBody body;
  const ImpedanceGains g = relative_damper_gains();
  const SwingingSetpoint D;
  EnergyTank tank(tank_params);
  EnergyTank spring_port_only(EnergyTankParams{tank_params.initial_J, 1e-9, 1e9});
  Posed X = D.X_WD(0) * geometry::inverse(g.X_BE);
  Twistd V = Twistd::Zero();
  const int substeps = 10;
  double tau = 0;
  const auto energy = [&](double tank_J) {
    return body.kinetic(V) + spring_energy(geometry::inverse(D.X_WD(tau)) * X * g.X_BE, g.stiffness) + tank_J;
  };
  const double H0 = energy(tank.energy_J());
  EnergyRun r;
  for (int k = 0; k * dt < duration_s; ++k) {
    const TankLimitedCommand c = tank_limited_impedance(X, V, D.X_WD(tau), D.V_D(tau), g, tank, dt);
    (void)spring_port_only.step(c.command.dissipated_W, c.command.setpoint_power_W, dt);
    r.reference_port_J += std::abs(c.command.reference_damping_power_W) * dt;
    r.lowest_tank_J = std::min(r.lowest_tank_J, tank.energy_J());
    for (int i = 0; i < substeps; ++i) {
      body.rk4(0, dt / substeps, X, V, [&](double, const Posed&, const Twistd&) { return c.command.W_B; });
    }
    tau += c.speed_fraction * dt;
    const double H = energy(tank.energy_J());
    r.worst_rise_J = std::max(r.worst_rise_J, H - H0);
    r.worst_drift_J = std::max(r.worst_drift_J, std::abs(H - H0));
    r.unpaid_rise_J = std::max(r.unpaid_rise_J, energy(spring_port_only.energy_J()) - H0);
  }
  r.final_tau = tau;
  return r;
}

TEST(TankLimitedImpedance, TheTankPaysForTheRelativeDampersMovingReference) {
  const EnergyRun r = run(EnergyTankParams{100, 5, 1e9}, 10.0);
  const EnergyRun fine = run(EnergyTankParams{100, 5, 1e9}, 10.0, 2.5e-4);
  std::printf("[ measured ] swinging setpoint, 10 s: energy drift %.2e J at 1 kHz, %.2e J at 4 kHz; unpaid (spring port "
              "only) rise %.3f J; reference port |flow| %.2f J\n",
              r.worst_drift_J, fine.worst_drift_J, r.unpaid_rise_J, r.reference_port_J);
  // Nothing supplies energy here, so kinetic + spring + tank stays put up to the sampled
  // control's integration error (a wrench held for a tick): first order in the tick, so it
  // shrinks about fourfold at a four times faster rate, and it is far below what the port moves.
  EXPECT_LT(r.worst_drift_J, 0.03);
  EXPECT_LT(fine.worst_drift_J, 0.35 * r.worst_drift_J);
  EXPECT_NEAR(r.final_tau, 10.0, 1e-9) << "a full tank pays for the whole motion";
  // The test can fail: with the spring's port paid alone, the stored energy climbs above the start.
  EXPECT_GT(r.unpaid_rise_J, 10 * r.worst_drift_J);
  EXPECT_GT(r.reference_port_J, 1.0);
}

TEST(TankLimitedImpedance, ATankThatCannotPayStopsTheSetpointInsteadOfInjecting) {
  const EnergyTankParams small{5.05, 5.0, 1e9};
  const EnergyRun r = run(small, 10.0);
  std::printf("[ measured ] tank 0.05 J above its minimum: rise %.2e J, lowest tank %.6f J, τ reached %.2f of 10 s\n",
              r.worst_rise_J, r.lowest_tank_J, r.final_tau);
  EXPECT_GE(r.lowest_tank_J, small.min_J);
  EXPECT_LT(r.worst_rise_J, 0.01) << "the loop may not hold more than it started with";
  EXPECT_LT(r.final_tau, 9.0) << "the setpoint must have been slowed";
}

TEST(TankLimitedImpedance, SpeedFractionIsTheLargestTheTankAffords) {
  const ImpedanceGains g = relative_damper_gains();
  const SwingingSetpoint D;
  const Posed X_WB = D.X_WD(0.1) * geometry::inverse(g.X_BE) * geometry::exp_se3(Twistd(0.05 * Twistd::Ones()));
  const Twistd V_B = (Twistd() << 0.1, -0.2, 0.0, -0.3, 0.1, 0.2).finished();
  const double dt = 5e-3;
  for (const double initial : {5.0, 5.001, 5.01, 5.1, 100.0}) {
    EnergyTank tank(EnergyTankParams{initial, 5.0, 500});
    const TankLimitedCommand c = tank_limited_impedance(X_WB, V_B, D.X_WD(0.1), D.V_D(0.1), g, tank, dt);
    EXPECT_GE(tank.energy_J(), 5.0);
    EXPECT_GE(c.speed_fraction, 0.0);
    EXPECT_LE(c.speed_fraction, 1.0);
    // What the tick really did to the tank: dissipation in, ports out, as the tank booked it.
    EXPECT_NEAR(tank.energy_J() - initial, (c.tank.stored_W - c.tank.granted_W) * dt, 1e-12);
    if (c.speed_fraction < 1.0) {
      // Any faster and the tank would have gone below its minimum: it is at it now.
      EXPECT_NEAR(tank.energy_J(), 5.0, 1e-9) << "initial " << initial;
    }
  }
  EnergyTank tank;
  EXPECT_THROW((void)tank_limited_impedance(X_WB, V_B, D.X_WD(0), D.V_D(0), g, tank, 0.0), std::invalid_argument);
}

TEST(TankLimitedImpedance, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  EnergyTank tank;
  const Posed I = Posed::Identity();
  const auto tick = [&](double dt, const Twistd& V_B) {
    return [&, dt, V_B] { (void)tank_limited_impedance(I, V_B, I, Twistd::Zero(), relative_damper_gains(), tank, dt); };
  };
  vbic::testing::expect_all_rejected({
      {"dt 0", tick(0.0, Twistd::Zero()), "dt"},
      {"dt -1", tick(-1.0, Twistd::Zero()), "dt"},
      {"dt NaN", tick(kNaN, Twistd::Zero()), "dt"},
      {"dt inf", tick(kInf, Twistd::Zero()), "dt"},
      {"V_B NaN", tick(0.005, Twistd::Constant(kNaN)), "finite"},
  });
  EXPECT_EQ(tank.energy_J(), EnergyTankParams{}.initial_J);  // nothing was taken from the tank
}

}  // namespace
}  // namespace vbic::control
