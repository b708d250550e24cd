#include "vbic/control/energy_tank.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace vbic::control {
namespace {

TEST(EnergyTank, BalanceClosesAndLimitsHold) {
  EnergyTank tank({100, 5, 500});
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> diss(0, 20), req(-10, 60);
  double in = 0, out = 0;
  const double dt = 0.004;
  for (int k = 0; k < 200000; ++k) {
    const TankStep s = tank.step(diss(rng), req(rng), dt);
    in += s.stored_W * dt;
    out += s.granted_W * dt;
    ASSERT_GE(tank.energy_J(), 5.0 - 1e-12);
    ASSERT_LE(tank.energy_J(), 500.0 + 1e-12);
    ASSERT_GE(s.granted_fraction, 0.0);
    ASSERT_LE(s.granted_fraction, 1.0);
  }
  EXPECT_NEAR(tank.energy_J(), 100.0 + in - out, 1e-6);  // every joule accounted for
  EXPECT_NEAR(tank.state(), std::sqrt(2 * tank.energy_J()), 1e-12);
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

}  // namespace
}  // namespace vbic::control
