#include "vbic/control/wrench_envelope.hpp"

#include "vbic/control/allocation.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <random>

namespace vbic::control {
namespace {

constexpr double kG = 9.81;
constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Matrix3d pitch(double rad) { return Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitY()).toRotationMatrix(); }

// Level hover, no contact: by symmetry each rotor carries m g / (6 cos tilt), and that is its margin.
TEST(WrenchEnvelope, HoverShareIsWeightOverSixCosTilt) {
  const robot::MultirotorDescription hexa = robot::make_tilted_hexarotor();
  const WrenchEnvelope envelope(hexa);
  const EnvelopeCheck e = envelope.check(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), {});
  const double share = hexa.mass_kg * kG / (6 * std::cos(47 * kDeg));
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(e.thrusts_N[i], share, 1e-9) << i;
  EXPECT_NEAR(e.worst_margin_N, share, 1e-9);  // min(λ − 0, 12.5 − λ) with λ ≈ 6.0
}

// The thrusts reproduce the wrench the pose needs: weight held, the tip's push, its moment.
TEST(WrenchEnvelope, ThrustsDeliverWeightAndTipForce) {
  const robot::MultirotorDescription hexa = robot::make_tilted_hexarotor();
  const WrenchEnvelope envelope(hexa);
  const WrenchAllocator allocator(hexa);
  const Eigen::Matrix3d R_WB = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  const Eigen::Vector3d f_W(3.0, -1.0, -2.0);
  const EnvelopeCheck e = envelope.check(R_WB, f_W, Eigen::Vector3d::UnitZ(), {});
  const geometry::Wrenchd W = allocator.wrench_map() * e.thrusts_N;
  const Eigen::Vector3d p_BE = hexa.tool.X_BE.translation();
  const Eigen::Vector3d f_B = R_WB.transpose() * f_W;
  EXPECT_LT((W.tail<3>() - (R_WB.transpose() * Eigen::Vector3d(0, 0, hexa.mass_kg * kG) + f_B)).norm(), 1e-9);
  EXPECT_LT((W.head<3>() - p_BE.cross(f_B)).norm(), 1e-9);
}

// Pitched without contact, the margin falls to zero at some angle β*. The allocator agrees: just
// below β* gravity compensation fits, just above it does not.
TEST(WrenchEnvelope, SaturationAngleAgreesWithTheAllocator) {
  const robot::MultirotorDescription hexa = robot::make_tilted_hexarotor();
  const WrenchEnvelope envelope(hexa);
  const WrenchAllocator allocator(hexa);
  const auto margin = [&](double b) {
    return envelope.check(pitch(b), Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), {}).worst_margin_N;
  };
  double lo = 0, hi = 90 * kDeg;
  ASSERT_GT(margin(lo), 0);
  ASSERT_LT(margin(hi), 0);
  for (int i = 0; i < 60; ++i) (margin(0.5 * (lo + hi)) > 0 ? lo : hi) = 0.5 * (lo + hi);
  const auto gravity_at = [&](double b) {
    geometry::Wrenchd W = geometry::Wrenchd::Zero();
    W.tail<3>() = pitch(b).transpose() * Eigen::Vector3d(0, 0, hexa.mass_kg * kG);
    return W;
  };
  std::printf("[ measured ] a level-hovering hexarotor pitched without contact saturates at %.1f deg\n", lo / kDeg);
  EXPECT_TRUE(allocator.allocate(gravity_at(lo - 0.5 * kDeg), gravity_at(lo - 0.5 * kDeg)).gravity_feasible);
  EXPECT_FALSE(allocator.allocate(gravity_at(lo + 0.5 * kDeg), gravity_at(lo + 0.5 * kDeg)).gravity_feasible);
  const EnvelopeCheck at = envelope.check(pitch(lo + 0.5 * kDeg), Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), {});
  EXPECT_LT(at.thrusts_N[at.worst_rotor], at.worst_at_upper ? hexa.max_thrust_N + 1 : 0.0);
}

// The disturbance and friction bounds are the worst case over directions: no sampled direction
// moves a rotor further, and the worst sampled one comes close.
TEST(WrenchEnvelope, UncertaintyShiftIsTheWorstCaseOverDirections) {
  const robot::MultirotorDescription hexa = robot::make_tilted_hexarotor();
  const WrenchEnvelope envelope(hexa);
  const Eigen::Matrix3d R_WB = pitch(-0.2);
  const Eigen::Vector3d n_W = -R_WB.col(0);
  const Eigen::Vector3d f_W = 5.0 * R_WB.col(0);
  const EnvelopeCheck base = envelope.check(R_WB, f_W, n_W, {});
  EnvelopeUncertainty wind_only, friction_only;
  wind_only.force_at_com_N = 2.0;
  friction_only.friction_N = 1.5;
  const EnvelopeCheck wind = envelope.check(R_WB, f_W, n_W, wind_only);
  const EnvelopeCheck fric = envelope.check(R_WB, f_W, n_W, friction_only);
  const WrenchAllocator allocator(hexa);
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  std::vector<double> worst_wind(6, 0), worst_fric(6, 0);
  for (int s = 0; s < 20000; ++s) {
    const Eigen::Vector3d d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    Eigen::Vector3d t = d - d.dot(n_W) * n_W;
    t.normalize();
    // Wind at the centre of mass: the rotors answer a force 2 d on B (through M⁻¹, the allocator's map).
    const Eigen::Matrix<double, 6, 1> W = (Eigen::Matrix<double, 6, 1>() << 0, 0, 0, 2.0 * d).finished();
    const Eigen::VectorXd dl = Eigen::Matrix<double, 6, 6>(allocator.wrench_map()).inverse() * W;
    for (int i = 0; i < 6; ++i) worst_wind[i] = std::max(worst_wind[i], std::abs(dl[i]));
    // Friction at the tip: the tool exerts f + 1.5 t on the surface.
    const EnvelopeCheck b = envelope.check(R_WB, f_W + 1.5 * t, n_W, {});
    for (int i = 0; i < 6; ++i) worst_fric[i] = std::max(worst_fric[i], std::abs(b.thrusts_N[i] - base.thrusts_N[i]));
  }
  for (int i = 0; i < 6; ++i) {
    const double bound = std::min(base.thrusts_N[i], hexa.max_thrust_N - base.thrusts_N[i]) - fric.margin_N[i];
    EXPECT_LE(worst_fric[i], bound + 1e-9) << i;
    EXPECT_GE(worst_fric[i], 0.99 * bound) << i;
    const double wind_bound = base.margin_N[i] - wind.margin_N[i];
    EXPECT_LE(worst_wind[i], wind_bound + 1e-9) << i;
    EXPECT_GE(worst_wind[i], 0.99 * wind_bound) << i;
  }
}

// A Gaussian gust of σ per axis moves rotor i by a Gaussian of σ ‖(M⁻¹)_{i,f}‖: k σ of it is
// what a worst-case force of norm k σ costs, to rounding; with the controller's corrections the
// two add in variance, less than their sum.
EnvelopeUncertainty bounds(double force_at_com_N, double friction_N) {
  EnvelopeUncertainty u;
  u.force_at_com_N = force_at_com_N;
  u.friction_N = friction_N;
  return u;
}

TEST(WrenchEnvelope, AGaussianGustCostsItsSigmaAlongEachRotor) {
  const robot::MultirotorDescription hexa = robot::make_tilted_hexarotor();
  const WrenchEnvelope envelope(hexa);
  const Eigen::Matrix3d R_WB = pitch(-0.3);
  const Eigen::Vector3d n_W = -R_WB.col(0), f_W = 5.0 * R_WB.col(0);
  EnvelopeUncertainty bound, gust, both;
  bound.force_at_com_N = 3.0;
  gust.gust_std_N = 1.0;
  gust.sigmas = 3.0;
  both = gust;
  both.correction_std_N = Eigen::VectorXd::Constant(6, 0.4);
  const EnvelopeCheck base = envelope.check(R_WB, f_W, n_W, {});
  const EnvelopeCheck b = envelope.check(R_WB, f_W, n_W, bound), g = envelope.check(R_WB, f_W, n_W, gust);
  const EnvelopeCheck c = envelope.check(R_WB, f_W, n_W, both);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(g.margin_N[i], b.margin_N[i], 1e-12) << i;
    const double gust_shift = base.margin_N[i] - g.margin_N[i];
    EXPECT_NEAR(base.margin_N[i] - c.margin_N[i], std::hypot(gust_shift, 3.0 * 0.4), 1e-12) << i;
  }
}

// The corrections' σ against the law itself: perturb the state the impedance law is given by
// samples of the noise, allocate the change of its wrench, and measure the rotors' spread.
TEST(WrenchEnvelope, CorrectionSigmaIsTheLawsResponseToStateNoise) {
  const robot::MultirotorDescription hexa = robot::make_tilted_hexarotor();
  const WrenchEnvelope envelope(hexa);
  ImpedanceGains gains;
  gains.stiffness = SpringStiffness::diagonal({60, 400, 400}, {25, 25, 25});
  gains.damping.diagonal() << 3, 3, 3, 20, 30, 30;
  gains.mass_kg = hexa.mass_kg;
  gains.X_BE = hexa.tool.X_BE;
  StateNoise noise{2e-4, 1e-3, 5e-3, 5e-3};
  const Eigen::VectorXd predicted = envelope.correction_std_N(gains, noise);
  const geometry::Posed X_WB = geometry::make_pose(pitch(-0.3), Eigen::Vector3d(0.2, 0.1, 1.5));
  const geometry::Posed X_WD = X_WB * gains.X_BE;
  const geometry::Twistd zero = geometry::Twistd::Zero();
  const ImpedanceCommand at_rest = impedance_wrench(X_WB, zero, X_WD, zero, gains);
  const Eigen::Matrix<double, 6, 6> M_inv = Eigen::Matrix<double, 6, 6>(WrenchAllocator(hexa).wrench_map()).inverse();
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  const int n = 20000;
  Eigen::VectorXd sum_sq = Eigen::VectorXd::Zero(6);
  for (int s = 0; s < n; ++s) {
    geometry::Twistd dx, dv;
    dx << noise.attitude_rad * Eigen::Vector3d(g(rng), g(rng), g(rng)), noise.position_m * Eigen::Vector3d(g(rng), g(rng), g(rng));
    dv << noise.angular_velocity_radps * Eigen::Vector3d(g(rng), g(rng), g(rng)),
        noise.linear_velocity_mps * Eigen::Vector3d(g(rng), g(rng), g(rng));
    const geometry::Posed X_noisy = X_WB * geometry::exp_se3(dx);
    const ImpedanceCommand c = impedance_wrench(X_noisy, dv, X_WD, zero, gains);
    // Gravity compensation turns with the attitude too: keep the law's correction only.
    const geometry::Wrenchd dW = (c.W_B - c.W_gravity_B) - (at_rest.W_B - at_rest.W_gravity_B);
    sum_sq += (M_inv * dW).cwiseAbs2();
  }
  const Eigen::VectorXd measured = (sum_sq / n).cwiseSqrt();
  std::printf("[ measured ] corrections' σ per rotor: predicted %.3f..%.3f N, sampled %.3f..%.3f N\n", predicted.minCoeff(),
              predicted.maxCoeff(), measured.minCoeff(), measured.maxCoeff());
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(measured[i] / predicted[i], 1.0, 0.03) << i;  // 5 σ of a σ from 20000 samples
}

TEST(WrenchEnvelope, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kNaN;
  const robot::MultirotorDescription hexa = robot::make_tilted_hexarotor();
  robot::MultirotorDescription no_rotors = hexa;
  no_rotors.rotors.clear();
  const WrenchEnvelope e(hexa);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d z = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::UnitX();
  vbic::testing::expect_all_rejected({
      {"no rotors", [&] { WrenchEnvelope w(no_rotors); }, "rotor"},
      {"NaN gravity", [&] { WrenchEnvelope w(hexa, kNaN); }, "gravity_mps2"},
      {"not a rotation", [&] { (void)e.check(2 * I, z, n, {}); }, "R_WB"},
      {"NaN rotation", [&] { (void)e.check(I * kNaN, z, n, {}); }, "R_WB"},
      {"huge force", [&] { (void)e.check(I, Eigen::Vector3d(kHuge, 0, 0), n, {}); }, "f_W"},
      {"zero normal", [&] { (void)e.check(I, z, z, {}); }, "n_W"},
      {"negative disturbance", [&] { (void)e.check(I, z, n, bounds(-1.0, 0.0)); }, "force_at_com_N"},
      {"NaN friction", [&] { (void)e.check(I, z, n, bounds(0.0, kNaN)); }, "friction_N"},
      {"negative gust", [&] { EnvelopeUncertainty u; u.gust_std_N = -1; (void)e.check(I, z, n, u); }, "gust_std_N"},
      {"corrections for 5 rotors", [&] { EnvelopeUncertainty u; u.correction_std_N = Eigen::VectorXd::Ones(5); (void)e.check(I, z, n, u); }, "correction_std_N"},
  });
}

}  // namespace
}  // namespace vbic::control
