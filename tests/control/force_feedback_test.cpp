// The force loop (issue 17 §2): it tracks f_d on a spring contact under a constant push with
// no steady-state error, and the tank pays for exactly the spring energy every step of the
// setpoint adds (energy conservation with the tool held), never going below its minimum.
#include "vbic/control/force_feedback.hpp"

#include "vbic/control/spatial_spring.hpp"

#include "support/contact_gains.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

namespace vbic::control {
namespace {

using geometry::Posed;

ImpedanceGains contact_gains() { return testing::contact_like_gains(); }

ForceFeedbackParams on(double bandwidth_hz = 3.0) {
  ForceFeedbackParams p;
  p.enabled = true;
  p.bandwidth_hz = bandwidth_hz;
  return p;
}

// A tool held by a surface stiffer than the spring (10⁴ against 60 N/m): the tip stays where the
// surface is, and the force is K_xx times D's depth beyond it plus whatever else pushes (a
// gust at the centre of mass, along the normal). D's x axis points into the surface (+x_W).
struct SpringContact {
  ImpedanceGains gains = contact_gains();
  Posed X_WE = geometry::make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1.0, 0.2, 1.5));
  double f_d = 5.0;
  Posed X_WD() const {  // δ_off = f_d / K_xx (eq. (7))
    Posed X = X_WE;
    X.translation().x() += f_d / gains.stiffness.K_t(0, 0);
    return X;
  }
  double force(const ForceFeedback& loop, double push_N) const {
    const Posed X_DpE = geometry::inverse(loop.corrected(X_WD())) * X_WE;
    return spring_wrench(X_DpE, gains.stiffness)[3] + push_N;  // the spring's push on E along x_D, plus the push
  }
  double spring_J(const ForceFeedback& loop) const {
    return spring_energy(Posed(geometry::inverse(loop.corrected(X_WD())) * X_WE), gains.stiffness);
  }
};

TEST(ForceFeedback, OffLeavesTheSetpointAsGivenBitForBit) {
  ForceFeedback loop;  // disabled by default
  EnergyTank tank;
  SpringContact c;
  const ForceFeedbackStep step = loop.step({5.0, 1.0, true}, c.X_WE, c.X_WD(), c.gains, tank, 0.005);
  EXPECT_EQ(step.correction_N, 0.0);
  EXPECT_EQ(tank.energy_J(), EnergyTank().energy_J());
  const Posed X = loop.corrected(c.X_WD());
  EXPECT_TRUE((X.matrix().array() == c.X_WD().matrix().array()).all());
  const geometry::Twistd V = (geometry::Twistd() << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6).finished();
  EXPECT_TRUE((loop.corrected_twist(V).array() == V.array()).all());
}

TEST(ForceFeedback, RejectsAConstantPushWithNoSteadyStateError) {
  // A 2 N push into the surface: eq. (7) alone presses 7 N; the loop brings it back to f_d, its
  // correction settling at −2 N, with the error decaying at about its bandwidth.
  for (const double push : {2.0, -1.5}) {
    SpringContact c;
    ForceFeedback loop(on(3.0));
    EnergyTank tank;
    const double dt = 0.005;
    double error_at_1s = 0;
    for (int k = 0; k < 600; ++k) {
      loop.step({c.f_d, c.force(loop, push), true}, c.X_WE, c.X_WD(), c.gains, tank, dt);
      if (k == 199) error_at_1s = c.force(loop, push) - c.f_d;
    }
    const double error = c.force(loop, push) - c.f_d;
    std::printf("[ measured ] push %+.1f N: force error %.2e N after 1 s, %.2e N after 3 s; correction %+.4f N\n", push,
                error_at_1s, error, loop.offset_m() * c.gains.stiffness.K_t(0, 0));
    EXPECT_LT(std::abs(error_at_1s), 0.01 * std::abs(push));  // e^{−2π·3·1} ≈ 6·10⁻⁹ of first order; the filter slows it
    EXPECT_LT(std::abs(error), 1e-6);
    EXPECT_NEAR(loop.offset_m() * c.gains.stiffness.K_t(0, 0), -push, 1e-5);
  }
}

TEST(ForceFeedback, TheTankPaysExactlyTheSpringEnergyEveryStepAdds) {
  // With the tool held, nothing else exchanges energy: spring + tank must stay what they were
  // (to rounding) through the correction's rise, its noise-driven jitter and its release.
  SpringContact c;
  ForceFeedback loop(on(5.0));
  EnergyTank tank;
  const double total0 = c.spring_J(loop) + tank.energy_J();
  double worst = 0, paid = 0;
  for (int k = 0; k < 2000; ++k) {
    const double push = 2.0 * std::sin(0.01 * k) + 0.3 * std::sin(1.7 * k);  // a slow gust and a jittery sensor
    const ForceFeedbackStep s = loop.step({c.f_d, c.force(loop, push), k < 1500}, c.X_WE, c.X_WD(), c.gains, tank, 0.005);
    paid += std::abs(s.paid_J);
    EXPECT_FALSE(s.refused);
    worst = std::max(worst, std::abs(c.spring_J(loop) + tank.energy_J() - total0));
  }
  std::printf("[ measured ] spring + tank drift %.2e J over %.3f J moved in and out\n", worst, paid);
  EXPECT_GT(paid, 0.05);
  EXPECT_LT(worst, 1e-11);
  EXPECT_LT(std::abs(loop.offset_m()) * c.gains.stiffness.K_t(0, 0), 1e-4);  // released after k = 1500: e^{−2.5 s / 0.2 s}
}

TEST(ForceFeedback, ATankAtItsMinimumRefusesTheStepsThatCostEnergy) {
  // Pressing harder stores energy in the spring: a tank at T_min cannot pay, so δ stays where
  // it is and the tank never drops below its minimum. Easing off returns energy and is taken.
  SpringContact c;
  ForceFeedback loop(on(3.0));
  EnergyTankParams tp;
  tp.min_J = 5.0;
  tp.initial_J = 5.0;
  EnergyTank tank(tp);
  const ForceFeedbackStep harder = loop.step({c.f_d, c.f_d - 2.0, true}, c.X_WE, c.X_WD(), c.gains, tank, 0.005);
  EXPECT_TRUE(harder.refused);
  EXPECT_EQ(loop.offset_m(), 0.0);
  EXPECT_GE(tank.energy_J(), tp.min_J);
  ForceFeedback easing(on(3.0));
  const ForceFeedbackStep softer = easing.step({c.f_d, c.f_d + 2.0, true}, c.X_WE, c.X_WD(), c.gains, tank, 0.005);
  EXPECT_FALSE(softer.refused);
  EXPECT_LT(softer.paid_J, 0.0);
  EXPECT_NEAR(tank.energy_J(), tp.min_J - softer.paid_J, 1e-12);
}

TEST(ForceFeedback, TheCorrectionStaysWithinItsBound) {
  // Out of contact the sensor reads nothing: the integrator runs into its bound and stops.
  SpringContact c;
  ForceFeedbackParams p = on(3.0);
  p.max_correction_N = 2.0;
  ForceFeedback loop(p);
  EnergyTank tank;
  for (int k = 0; k < 400; ++k) loop.step({c.f_d, 0.0, true}, c.X_WE, c.X_WD(), c.gains, tank, 0.005);
  EXPECT_NEAR(loop.offset_m() * c.gains.stiffness.K_t(0, 0), 2.0, 1e-12);
}

TEST(ForceFeedback, TheCorrectedSetpointRidesOnD) {
  // D' = D · Trans(δ x̂): its twist, with δ held, is D's plus ω × δ x̂ (a point fixed in D).
  ForceFeedback loop(on(3.0));
  EnergyTank tank;
  SpringContact c;
  loop.step({c.f_d, c.f_d - 1.0, true}, c.X_WE, c.X_WD(), c.gains, tank, 0.005);
  const double delta = loop.offset_m();
  ASSERT_GT(delta, 0.0);
  const geometry::Twistd V_D = (geometry::Twistd() << 0.3, -0.2, 0.5, 0.05, 0.01, -0.02).finished();
  const double h = 1e-6;
  const Posed X0 = loop.corrected(c.X_WD());
  const Posed X1 = loop.corrected(Posed(c.X_WD() * geometry::exp_se3(geometry::Twistd(h * V_D))));
  const geometry::Twistd numeric = geometry::log_se3(Posed(geometry::inverse(X0) * X1)) / h;
  EXPECT_LT((numeric - loop.corrected_twist(V_D)).norm(), 1e-5);
}

TEST(ForceFeedback, RejectsBadParamsAndInput) {
  using testing::kNaN;
  SpringContact c;
  EnergyTank tank;
  const auto with = [](auto change) {
    ForceFeedbackParams p = on();
    change(p);
    return p;
  };
  testing::expect_all_rejected({
      {"bandwidth 0", [&] { ForceFeedback(with([](auto& p) { p.bandwidth_hz = 0; })); }, "bandwidth_hz"},
      {"bandwidth 50", [&] { ForceFeedback(with([](auto& p) { p.bandwidth_hz = 50; })); }, "bandwidth_hz"},
      {"bound NaN", [&] { ForceFeedback(with([](auto& p) { p.max_correction_N = kNaN; })); }, "max_correction_N"},
      {"release 0", [&] { ForceFeedback(with([](auto& p) { p.release_time_s = 0; })); }, "release_time_s"},
      {"dt 0", [&] { ForceFeedback(on()).step({5, 5, true}, c.X_WE, c.X_WD(), c.gains, tank, 0.0); }, "dt"},
      {"force NaN", [&] { ForceFeedback(on()).step({5, kNaN, true}, c.X_WE, c.X_WD(), c.gains, tank, 0.005); }, "forces"},
  });
}

}  // namespace
}  // namespace vbic::control
