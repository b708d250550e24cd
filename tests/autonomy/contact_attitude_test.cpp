#include "vbic/autonomy/contact_attitude.hpp"

#include "vbic/planning/interaction_trajectory.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>

namespace vbic::autonomy {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Samples on a surface whose normal faces the robot (−x) and leans up by `lean_deg` (pitch).
std::vector<ContactSample> leaning(double lean_from_deg, double lean_to_deg, int n = 40, double f = 5.0) {
  std::vector<ContactSample> out;
  for (int k = 0; k < n; ++k) {
    const double lean = (lean_from_deg + (n > 1 ? (lean_to_deg - lean_from_deg) * k / (n - 1) : 0.0)) * kDeg;
    ContactSample s;
    s.n_W = Eigen::Vector3d(-std::cos(lean), 0.0, std::sin(lean));
    s.f_d_N = f;
    s.R_WD_nominal = *planning::desired_rotation(s.n_W, 0.0);
    s.accel_mps2 = 0.1;
    out.push_back(s);
  }
  return out;
}

double angle_between(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

// A wall the vehicle presses on level: nothing to gain, the nominal frames are kept exactly.
TEST(ContactAttitude, AComfortableWallKeepsTheNominalFrames) {
  const robot::MultirotorDescription hexa = robot::make_tilted_hexarotor();
  ContactAttitudeParams p;
  p.roll_free = true;
  p.max_tilt_rad = 10 * kDeg;
  const auto samples = leaning(0, 0);
  const ContactAttitudePlan plan = plan_contact_attitude(hexa, samples, p);
  EXPECT_FALSE(plan.deviates);
  EXPECT_FALSE(plan.first_infeasible);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    EXPECT_EQ(plan.R_WD[k], samples[k].R_WD_nominal);
    EXPECT_GE(plan.margin_N[k], p.comfort_margin_N);
  }
}

// Friction along the path is one of the directions the worst case bounds: the margin with it is
// the envelope's check with the tool dragging μ f_d along the slide, never below the worst case's.
TEST(ContactAttitude, FrictionAlongThePathIsOneOfTheWorstCasesDirections) {
  const robot::MultirotorDescription hexa = robot::make_tilted_hexarotor();
  std::vector<ContactSample> samples = leaning(30, 30, 24);
  for (std::size_t k = 0; k < samples.size(); ++k) {  // around a circle on the leaning face
    const double a = 2 * std::numbers::pi * static_cast<double>(k) / samples.size();
    const Eigen::Vector3d u = samples[k].R_WD_nominal.col(1), v = samples[k].R_WD_nominal.col(2);
    samples[k].slide_direction_W = -std::sin(a) * u + std::cos(a) * v;
  }
  ContactAttitudeParams worst, along;
  along.friction_along_path = true;
  const ContactAttitudePlan w = plan_contact_attitude(hexa, samples, worst);
  const ContactAttitudePlan g = plan_contact_attitude(hexa, samples, along);
  const control::WrenchEnvelope envelope(hexa);
  double gained = 0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const ContactSample& s = samples[k];
    control::EnvelopeUncertainty u;
    u.force_at_com_N = hexa.mass_kg * s.accel_mps2;
    const Eigen::Vector3d f_W = -s.f_d_N * s.n_W + along.friction * s.f_d_N * s.slide_direction_W;
    EXPECT_NEAR(g.margin_N[k], envelope.check(s.R_WD_nominal * hexa.tool.X_BE.linear().transpose(), f_W, s.n_W, u).worst_margin_N, 1e-12);
    EXPECT_GE(g.margin_N[k], w.margin_N[k] - 1e-12) << k;
    gained = std::max(gained, g.margin_N[k] - w.margin_N[k]);
  }
  EXPECT_GT(gained, 0.5);  // the boom makes the worst direction costly: knowing it pays
}

// Leaning up, the nominal pitch runs a rotor into a limit; a tilt of the tool within the bound
// gives margin back, smoothly along the path.
TEST(ContactAttitude, TiltingTheToolRecoversMarginOnALeaningSurface) {
  const robot::MultirotorDescription hexa = robot::make_tilted_hexarotor();
  ContactAttitudeParams p;
  p.max_tilt_rad = 15 * kDeg;
  // Find the lean where the nominal margin drops below min: beyond it the plan must tilt.
  double lean = 0;
  while (lean < 80 && plan_contact_attitude(hexa, leaning(lean, lean, 1), ContactAttitudeParams{}).margin_N[0] > 0.5) lean += 1;
  std::printf("[ measured ] the nominal frame's margin falls below 0.5 N at a lean of %.0f deg\n", lean);
  ASSERT_LT(lean, 80);
  const auto samples = leaning(lean - 20, lean + 3);
  const ContactAttitudePlan plan = plan_contact_attitude(hexa, samples, p);
  EXPECT_TRUE(plan.deviates);
  EXPECT_LT(plan.nominal_margin_N.back(), 0.5);
  EXPECT_GT(plan.margin_N.back(), plan.nominal_margin_N.back() + 0.3);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    EXPECT_LE(plan.tilt_rad[k], p.max_tilt_rad + 1e-9) << k;
    EXPECT_GE(plan.margin_N[k], std::min(plan.nominal_margin_N[k], p.comfort_margin_N) - 0.2) << k;
    if (k > 0) {
      EXPECT_LT(angle_between(plan.R_WD[k - 1], plan.R_WD[k]), 3 * kDeg) << k;  // nominal turns 0.6°/sample
    }
  }
}

// Facing straight up (tool vertical, body pitched 90°) nothing within 10° keeps the weight:
// infeasible at the first sample, with the saturating rotor named.
TEST(ContactAttitude, AnUpwardFacingSurfaceIsInfeasibleAtItsFirstSample) {
  const robot::MultirotorDescription hexa = robot::make_tilted_hexarotor();
  ContactAttitudeParams p;
  p.roll_free = true;
  p.max_tilt_rad = 10 * kDeg;
  const ContactAttitudePlan plan = plan_contact_attitude(hexa, leaning(89, 60, 10), p);
  ASSERT_TRUE(plan.first_infeasible);
  EXPECT_EQ(*plan.first_infeasible, 0u);
  EXPECT_GE(plan.infeasible_rotor, 0);
  EXPECT_LT(plan.infeasible_rotor, 6);
  EXPECT_LT(plan.margin_N[0], p.min_margin_N);
}

// Wind declared: the same surface has less margin, by at least the bound times the smallest row.
TEST(ContactAttitude, DeclaredWindCostsMargin) {
  const robot::MultirotorDescription hexa = robot::make_tilted_hexarotor();
  ContactAttitudeParams calm, windy;
  windy.disturbance_N = 3.0;
  const auto s = leaning(20, 20, 1);
  EXPECT_LT(plan_contact_attitude(hexa, s, windy).margin_N[0], plan_contact_attitude(hexa, s, calm).margin_N[0] - 0.3);
}

TEST(ContactAttitude, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kNaN;
  const robot::MultirotorDescription hexa = robot::make_tilted_hexarotor();
  const auto ok = leaning(0, 0, 3);
  auto bad_normal = ok;
  bad_normal[1].n_W *= 2;
  auto bad_frame = ok;
  bad_frame[2].R_WD_nominal = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();  // x = −e_x = n
  auto bad_force = ok;
  bad_force[0].f_d_N = kNaN;
  ContactAttitudeParams tilt;
  tilt.max_tilt_rad = 1.0;
  ContactAttitudeParams margins;
  margins.comfort_margin_N = -1.0;
  ContactAttitudeParams smooth;
  smooth.smoothing_samples = -1;
  vbic::testing::expect_all_rejected({
      {"no samples", [&] { (void)plan_contact_attitude(hexa, {}, {}); }, "samples"},
      {"non-unit normal", [&] { (void)plan_contact_attitude(hexa, bad_normal, {}); }, "sample 1"},
      {"frame not along -n", [&] { (void)plan_contact_attitude(hexa, bad_frame, {}); }, "sample 2"},
      {"NaN force", [&] { (void)plan_contact_attitude(hexa, bad_force, {}); }, "f_d_N"},
      {"tilt beyond 30 deg", [&] { (void)plan_contact_attitude(hexa, ok, tilt); }, "max_tilt_rad"},
      {"comfort below min", [&] { (void)plan_contact_attitude(hexa, ok, margins); }, "comfort_margin_N"},
      {"negative smoothing", [&] { (void)plan_contact_attitude(hexa, ok, smooth); }, "smoothing_samples"},
  });
}

}  // namespace
}  // namespace vbic::autonomy
