#include "vbic/control/energy_tank.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>

namespace vbic::control {
namespace {

// The tank's energy against an independent ledger: the energy that flowed in (every watt the
// damper dissipated, plus what the ports handed back: the inputs, not the tank's own report)
// and out (what it granted), summed in long double. What the ledger holds beyond the tank is
// the energy spilled at T_max; it may only grow, and only on steps where the tank was full.
// Random sequences of dissipation, requests (of either sign) and steps, some draining the
// tank onto T_min, some filling it onto T_max.
struct Regime {
  double dissipated_max_W, request_min_W, request_max_W;
};

TEST(EnergyTank, BalanceClosesAndLimitsHold) {
  const EnergyTankParams p{100, 5, 500};
  // Per-step slack: the tank sums in double (a few ulp of T_max ≈ 1e-13 J) and snaps onto a
  // limit when within 1e-12 T_max = 5e-10 J of it; 1e-9 J covers both with room.
  const long double step_slack_J = 1e-9L;
  int full_steps = 0, empty_steps = 0, partial_grants = 0, spills = 0;
  double worst_gap = 0;
  for (const Regime regime : {Regime{20, -10, 60}, Regime{60, -20, 10}, Regime{2, -1, 40}, Regime{30, -30, 30}}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      SCOPED_TRACE(::testing::Message() << "regime " << regime.dissipated_max_W << "/" << regime.request_min_W << "/"
                                        << regime.request_max_W << " seed " << seed);
      EnergyTank tank(p);
      std::mt19937_64 rng(seed);
      std::uniform_real_distribution<double> diss(0, regime.dissipated_max_W), req(regime.request_min_W, regime.request_max_W),
          step(1e-4, 1e-2);
      std::bernoulli_distribution idle(0.1);  // now and then no flow at all
      long double in = 0, out = 0, spilled = 0;
      for (int k = 0; k < 50000; ++k) {
        const double before = tank.energy_J();
        const double dissipated = idle(rng) ? 0.0 : diss(rng);
        const double requested = idle(rng) ? 0.0 : req(rng);
        const double dt = step(rng);
        const TankStep s = tank.step(dissipated, requested, dt);
        const double after = tank.energy_J();
        // The grant is what was asked, scaled by the fraction the controller is told.
        const double demand = std::max(0.0, requested);
        ASSERT_GE(s.granted_fraction, 0.0);
        ASSERT_LE(s.granted_fraction, 1.0);
        ASSERT_GE(s.granted_W, 0.0);
        ASSERT_NEAR(s.granted_W, s.granted_fraction * demand, 1e-12 * (1 + demand));
        in += (static_cast<long double>(dissipated) + std::max(0.0, -requested)) * dt;
        out += static_cast<long double>(s.granted_W) * dt;
        // Limits.
        ASSERT_GE(after, p.min_J);
        ASSERT_LE(after, p.max_J);
        // The ledger: the tank never holds more than came in minus what went out...
        const long double spill_now = p.initial_J + in - out - after;
        ASSERT_GE(spill_now - spilled, -step_slack_J) << "step " << k << ": the tank made energy";
        // ...and what it holds less is spilled at T_max only: before paying out, it was full.
        if (spill_now - spilled > step_slack_J) {
          ++spills;
          ASSERT_NEAR(after + s.granted_W * dt, p.max_J, 1e-9) << "step " << k << ": energy lost below T_max";
        }
        spilled = std::max(spilled, spill_now);
        // A request is cut only when the tank has nothing left above T_min.
        if (s.granted_W < demand) {
          ++partial_grants;
          ASSERT_NEAR(after, p.min_J, 1e-9) << "step " << k << ": a request was cut with energy left";
        }
        // With no request and no spill, the tank is up by exactly the energy that came in.
        if (demand == 0 && before + (dissipated + std::max(0.0, -requested)) * dt < p.max_J - 1e-9) {
          ASSERT_NEAR(after - before, (dissipated - std::min(0.0, requested)) * dt, 1e-9);
        }
        full_steps += after == p.max_J;
        empty_steps += after == p.min_J;
      }
      // Over the whole run: every joule accounted for. The slack is the per-step slack summed.
      const double gap = static_cast<double>(p.initial_J + in - out - spilled) - tank.energy_J();
      worst_gap = std::max(worst_gap, std::abs(gap));
      EXPECT_NEAR(gap, 0.0, 50000 * 1e-9);
      EXPECT_NEAR(tank.state(), std::sqrt(2 * tank.energy_J()), 1e-12);
    }
  }
  std::printf("tank against the ledger: worst final gap %.3g J\n", worst_gap);
  std::printf("tank: %d steps full, %d empty, %d requests cut, %d spills\n", full_steps, empty_steps, partial_grants, spills);
  // The sequences did reach both limits, or the checks above proved little.
  EXPECT_GT(full_steps, 1000);
  EXPECT_GT(empty_steps, 1000);
  EXPECT_GT(partial_grants, 1000);
  EXPECT_GT(spills, 1000);
}

// Far from both limits the tank is a pure integrator of the power flows: against the ledger to
// the rounding of a double sum (the tank's) versus a long double one (ours).
TEST(EnergyTank, AwayFromTheLimitsTheTankIntegratesThePowerExactly) {
  EnergyTank tank({1000, 5, 1e6});
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> diss(0, 20), req(-15, 25), step(1e-4, 1e-2);
  long double in = 0, out = 0;
  double worst = 0;
  for (int k = 0; k < 200000; ++k) {
    const double dissipated = diss(rng), requested = req(rng), dt = step(rng);
    const TankStep s = tank.step(dissipated, requested, dt);
    ASSERT_DOUBLE_EQ(s.granted_fraction, 1.0) << "the premise: never near T_min";
    in += (static_cast<long double>(dissipated) + std::max(0.0, -requested)) * dt;
    out += static_cast<long double>(std::max(0.0, requested)) * dt;  // what was asked, not what the tank says it paid
    worst = std::max(worst, static_cast<double>(std::fabs(1000 + in - out - tank.energy_J())));
  }
  // 2e5 double additions of terms ≲ 0.25 J into a sum that grows to ~6e3 J: each rounds by
  // ≤ ulp(8192)/2 ≈ 9.1e-13 J, so ≲ 2e-7 J even if every rounding went the same way (a random
  // walk gives ~4e-10 J). Dropping or mis-scaling any flow costs joules.
  EXPECT_LT(worst, 2e5 * 9.1e-13);
  std::printf("tank against the ledger: worst %.3g J over %.1f J\n", worst, tank.energy_J());
  EXPECT_GT(tank.energy_J(), 1000 + 0.9 * 200000 * 0.005 * 2.5);  // the premise: it really moved (net ≈ +2.6 W)
}

TEST(EnergyTank, SwitchesThePortsOffWhenEmptyAndStopsFillingWhenFull) {
  EnergyTank tank({10, 5, 20});
  // 1 W for 4 s would take 4 J: granted in full, leaving 6 J.
  for (int k = 0; k < 400; ++k) EXPECT_DOUBLE_EQ(tank.step(0, 1.0, 0.01).granted_fraction, 1.0);
  EXPECT_NEAR(tank.energy_J(), 6.0, 1e-9);
  // Asking 10 W for 1 s: only the 1 J above T_min is paid, then nothing.
  double paid = 0;
  for (int k = 0; k < 100; ++k) paid += tank.step(0, 10.0, 0.01).granted_W * 0.01;
  EXPECT_NEAR(paid, 1.0, 1e-9);
  EXPECT_TRUE(tank.empty());
  EXPECT_DOUBLE_EQ(tank.step(0, 10.0, 0.01).granted_fraction, 0.0);
  // Dissipation refills it, up to T_max.
  for (int k = 0; k < 10000; ++k) tank.step(50.0, 0.0, 0.01);
  EXPECT_NEAR(tank.energy_J(), 20.0, 1e-9);
  EXPECT_NEAR(tank.step(50.0, 0.0, 0.01).stored_W, 0.0, 1e-9);
}

TEST(EnergyTank, RejectsBadInput) {
  EXPECT_THROW(EnergyTank({1, 5, 500}), std::invalid_argument);
  EnergyTank t;
  EXPECT_THROW(t.step(-1, 0, 0.01), std::invalid_argument);
  EXPECT_THROW(t.step(0, std::nan(""), 0.01), std::invalid_argument);
  EXPECT_THROW(t.step(0, 0, 0), std::invalid_argument);
}

TEST(EnergyTank, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const auto tank_with = [](double initial, double min, double max) {
    return [=] { EnergyTank t(EnergyTankParams{initial, min, max}); };
  };
  EnergyTank tank;
  vbic::testing::expect_all_rejected({
      {"initial NaN", tank_with(kNaN, 5, 500), "initial_J"},
      {"max inf", tank_with(100, 5, kInf), "max_J"},
      {"min 0", tank_with(100, 0, 500), "min_J"},
      {"min above initial", tank_with(100, 200, 500), "min_J"},
      {"initial above max", tank_with(600, 5, 500), "max_J"},
      {"dissipated NaN", [&] { (void)tank.step(kNaN, 0, 0.01); }, "dissipated"},
      {"dissipated inf", [&] { (void)tank.step(kInf, 0, 0.01); }, "dissipated"},
      {"dissipated < 0", [&] { (void)tank.step(-1, 0, 0.01); }, "dissipated"},
      {"requested NaN", [&] { (void)tank.step(0, kNaN, 0.01); }, "requested"},
      {"requested -inf", [&] { (void)tank.step(0, -kInf, 0.01); }, "requested"},
      {"dt 0", [&] { (void)tank.step(0, 0, 0.0); }, "dt"},
      {"dt NaN", [&] { (void)tank.step(0, 0, kNaN); }, "dt"},
      {"dt inf", [&] { (void)tank.step(0, 0, kInf); }, "dt"},
  });
  // Huge finite powers and steps keep the tank within its limits (no overflow into them).
  for (const auto& [in, out, dt] : {std::tuple{kHuge, 0.0, 1.0}, {0.0, kHuge, 1.0}, {kHuge, kHuge, 1e300}, {1.0, 1.0, 1e-320}}) {
    EnergyTank t;
    const TankStep s = t.step(in, out, dt);
    EXPECT_GE(t.energy_J(), t.params().min_J);
    EXPECT_LE(t.energy_J(), t.params().max_J);
    EXPECT_TRUE(std::isfinite(s.granted_fraction) && s.granted_fraction >= 0 && s.granted_fraction <= 1);
  }
}

}  // namespace
}  // namespace vbic::control
