#include "vbic/control/allocation.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace vbic::control {
namespace {

using geometry::Wrenchd;

constexpr double kG = 9.81;

Wrenchd gravity_compensation(const robot::MultirotorDescription& h) {
  Wrenchd W = Wrenchd::Zero();
  W[5] = h.mass_kg * kG;  // level body: push up with m g
  return W;
}

TEST(Allocation, InvertsTheWrenchMapWithinLimits) {
  const auto h = robot::make_tilted_hexarotor();
  const WrenchAllocator a(h);
  const Eigen::MatrixXd M = a.wrench_map();
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  int feasible = 0;
  for (int trial = 0; trial < 500; ++trial) {
    Wrenchd W = gravity_compensation(h);
    for (int i = 0; i < 3; ++i) W[i] += 0.3 * n(rng);   // N·m
    for (int i = 3; i < 6; ++i) W[i] += 2.0 * n(rng);   // N
    const AllocationResult r = a.allocate(W, gravity_compensation(h));
    EXPECT_TRUE((r.thrusts_N.array() >= h.min_thrust_N - 1e-12).all() && (r.thrusts_N.array() <= h.max_thrust_N + 1e-12).all());
    EXPECT_LT((M * r.thrusts_N - r.achieved).norm(), 1e-12);
    if (!r.saturated) {
      ++feasible;
      EXPECT_LT((r.achieved - W).norm(), 1e-9);  // feasible: exact
      EXPECT_DOUBLE_EQ(r.scale, 1.0);
    }
  }
  EXPECT_GT(feasible, 400);  // most of these small requests fit
}

TEST(Allocation, HoverMatchesTheTiltedLayout) {
  const auto h = robot::make_tilted_hexarotor();
  const WrenchAllocator a(h);
  const AllocationResult r = a.allocate(gravity_compensation(h), gravity_compensation(h));
  // Each rotor's vertical share is cos(47°): Σλ = m g / cos α (1.466 m g, shared/docs table).
  EXPECT_NEAR(r.thrusts_N.sum() / (h.mass_kg * kG), 1.0 / std::cos(47 * std::numbers::pi / 180), 1e-9);
  EXPECT_NEAR(r.thrusts_N.sum() / (h.mass_kg * kG), 1.466, 1e-3);
  // cond(M) mixes N·m and N rows, so it depends on units; shared/docs quotes 4.0 for 47°, with
  // a layout whose details differ: here it must simply be well conditioned.
  EXPECT_LT(a.condition_number(), 6.0);
  EXPECT_LT((r.thrusts_N.array() - r.thrusts_N.mean()).abs().maxCoeff(), 1e-9);  // symmetric
  const Eigen::VectorXd w = a.rotor_speeds(r.thrusts_N);
  EXPECT_NEAR(h.thrust_coefficient * w[0] * w[0], r.thrusts_N[0], 1e-9);
}

TEST(Allocation, KeepsGravityCompensationAndReportsTheShortfall) {
  const auto h = robot::make_tilted_hexarotor();
  const WrenchAllocator a(h);
  const Wrenchd Wg = gravity_compensation(h);
  Wrenchd W = Wg;
  W[3] = 60.0;  // far more lateral force than the rotors give
  W[1] = 3.0;
  const AllocationResult r = a.allocate(W, Wg);
  EXPECT_TRUE(r.saturated);
  EXPECT_GT(r.scale, 0.0);
  EXPECT_LT(r.scale, 1.0);
  // What is delivered is gravity compensation plus a scaled copy of the rest ...
  EXPECT_LT((r.achieved - (Wg + r.scale * (W - Wg))).norm(), 1e-9);
  // ... the shortfall is exactly what is missing, and some rotor sits at a limit.
  EXPECT_LT((r.shortfall - (1.0 - r.scale) * (W - Wg)).norm(), 1e-9);
  const double at_limit = std::min((r.thrusts_N.array() - h.min_thrust_N).abs().minCoeff(),
                                   (r.thrusts_N.array() - h.max_thrust_N).abs().minCoeff());
  EXPECT_LT(at_limit, 1e-9);

  // Gravity itself out of reach (a robot far too heavy): clamped and flagged.
  auto heavy = h;
  heavy.mass_kg = 20;
  const WrenchAllocator b(heavy);
  const AllocationResult rh = b.allocate(gravity_compensation(heavy), gravity_compensation(heavy));
  EXPECT_FALSE(rh.gravity_feasible);
  EXPECT_TRUE((rh.thrusts_N.array() <= heavy.max_thrust_N + 1e-12).all());
  EXPECT_THROW((void)a.allocate(Wrenchd::Constant(std::nan("")), Wg), std::invalid_argument);
}

// The force envelope of the 47° layout while hovering: the ratio test's largest lateral force
// against a brute-force scan of feasibility.
TEST(Allocation, LateralForceEnvelopeMatchesBruteForce) {
  const auto h = robot::make_tilted_hexarotor();
  const WrenchAllocator a(h);
  const Wrenchd Wg = gravity_compensation(h);
  const Eigen::Matrix<double, 6, 6> M_inv = Eigen::Matrix<double, 6, 6>(a.wrench_map()).inverse();
  for (int k = 0; k < 12; ++k) {
    const double ang = 2 * std::numbers::pi * k / 12;
    Wrenchd dir = Wrenchd::Zero();
    dir[3] = std::cos(ang);
    dir[4] = std::sin(ang);
    const AllocationResult r = a.allocate(Wg + 100.0 * dir, Wg);
    const double envelope = 100.0 * r.scale;
    double brute = 0;
    for (double F = 0; F < 40; F += 1e-3) {
      const Eigen::VectorXd l = M_inv * (Wg + F * dir);
      if ((l.array() < h.min_thrust_N).any() || (l.array() > h.max_thrust_N).any()) break;
      brute = F;
    }
    EXPECT_NEAR(envelope, brute, 1.5e-3) << "direction " << k;
    EXPECT_GT(envelope, 10.0);  // the tilted layout pushes sideways with about 13-15 N
    EXPECT_LT(envelope, 18.0);
  }
}

TEST(Allocation, RejectsAnUnderactuatedLayout) {
  robot::TiltedHexarotorParams p;
  p.tilt_deg = 0;  // a flat hexarotor cannot push sideways
  EXPECT_THROW(WrenchAllocator(robot::make_tilted_hexarotor(p)), std::invalid_argument);
}

TEST(Allocation, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  constexpr double kMax = std::numeric_limits<double>::max();
  const robot::MultirotorDescription hexa = robot::make_tilted_hexarotor();
  const WrenchAllocator allocator(hexa);
  const Wrenchd g = gravity_compensation(hexa);
  robot::MultirotorDescription no_rotors = hexa;
  no_rotors.rotors.clear();
  const auto with_component = [](double v, int i) {
    Wrenchd W = Wrenchd::Zero();
    W[i] = v;
    return W;
  };
  vbic::testing::expect_all_rejected({
      {"invalid description", [&] { WrenchAllocator a(no_rotors); }, "rotor"},
      {"NaN wrench", [&] { (void)allocator.allocate(with_component(kNaN, 2), g); }, "finite"},
      {"inf gravity", [&] { (void)allocator.allocate(g, with_component(kInf, 5)); }, "finite"},
      {"DBL_MAX against -DBL_MAX (their difference overflows)",
       [&] { (void)allocator.allocate(with_component(kMax, 5), with_component(-kMax, 5)); }, "overflow"},
      {"no thrusts", [&] { (void)allocator.rotor_speeds(Eigen::VectorXd()); }, "6"},
      {"NaN thrust", [&] { (void)allocator.rotor_speeds(Eigen::VectorXd::Constant(6, kNaN)); }, "finite"},
      {"negative thrust", [&] { (void)allocator.rotor_speeds(Eigen::VectorXd::Constant(6, -1.0)); }, "non-negative"},
  });
  // Large requests whose thrusts stay representable saturate as documented, with finite thrusts.
  for (const double big : {1e150, kHuge, kMax}) {
    const AllocationResult r = allocator.allocate(with_component(big, 3), g);
    EXPECT_TRUE(r.thrusts_N.allFinite()) << big;
    EXPECT_TRUE(r.saturated) << big;
    EXPECT_GE(r.scale, 0.0);
  }
}

}  // namespace
}  // namespace vbic::control
