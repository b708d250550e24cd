#include "vbic/autonomy/setpoint_ramp.hpp"

#include "vbic/geometry/so3.hpp"
#include "vbic/autonomy/default_gains.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace vbic::autonomy {
namespace {

using geometry::Posed;

TEST(SetpointRamp, RunsTheGeodesicAtTheSpeedLimitWithAConsistentTwist) {
  geometry::Posed A = geometry::Posed::Identity(), B = geometry::Posed::Identity();
  A.translation() = Eigen::Vector3d(0.1, 0.2, 1.5);
  B.translation() = Eigen::Vector3d(0.6, 0.2, 1.5);
  B.linear() = geometry::exp_so3(Eigen::Vector3d(0, 0, 0.3));
  const SetpointRamp ramp = make_setpoint_ramp(A, B, 0.05, 0.5, 0.0, 5.0);
  EXPECT_NEAR(ramp.duration_s, 10.0, 0.2);  // 0.5 m at 5 cm/s (the rotation needs only 0.6 s)
  EXPECT_TRUE(ramp.source(0).X_WD.isApprox(A, 1e-12));
  EXPECT_TRUE(ramp.source(ramp.duration_s).X_WD.isApprox(B, 1e-12));
  EXPECT_TRUE(ramp.source(1e3).X_WD.isApprox(B, 1e-12));
  EXPECT_EQ(ramp.source(1e3).V_D, geometry::Twistd::Zero());
  EXPECT_NEAR(ramp.source(ramp.duration_s / 2).desired_force_N, 2.5, 1e-12);
  // V_D is the body twist of D: X(τ + h) ≈ X(τ) exp(h V_D).
  const double tau = 3.0, h = 1e-6;
  const planning::SetpointSample s = ramp.source(tau);
  const geometry::Posed predicted = s.X_WD * geometry::exp_se3(geometry::Twistd(h * s.V_D));
  EXPECT_TRUE(predicted.isApprox(ramp.source(tau + h).X_WD, 1e-12));
}

TEST(SetpointRamp, RejectsBadInput) {
  const geometry::Posed A = geometry::Posed::Identity();
  EXPECT_THROW((void)make_setpoint_ramp(A, A, 0.0), std::invalid_argument);
  geometry::Posed bad = A;
  bad.linear() *= 3.0;
  EXPECT_THROW((void)make_setpoint_ramp(A, bad, 0.1), std::invalid_argument);
}


// The press after the touch: with the tool held at the surface (it barely moves in contact),
// the interaction gains' spring and damper press with exactly the preload at once, then the
// smoothstep force, rising monotonically to f_d with no overshoot where the ramp ends.
TEST(PressRamp, TheToolAtRestIsPressedWithTheSmoothstepForceAndNoOvershoot) {
  const robot::MultirotorDescription robot = robot::make_tilted_hexarotor();
  const control::ImpedanceGains gains = interaction_gains(robot);
  const double k = normal_stiffness_N_per_m(gains), lag = gains.damping(3, 3) / k;
  const double f_d = 5.0, rise = 1.0;
  // The tool touches at E, the surface's normal along −x_D; D's goal is δ_off = f_d / k inside.
  const Posed X_WE = geometry::make_pose(Eigen::Matrix3d(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ())),
                                         Eigen::Vector3d(1.2, 0.1, 1.5));
  const Posed X_WB = X_WE * geometry::inverse(robot.tool.X_BE);
  Posed goal = X_WE;
  goal.translation() += (f_d / k) * X_WE.linear().col(0);
  const double preload = 1.0;
  const SetpointRamp press = make_press_ramp(X_WE, goal, rise, lag, preload, f_d);
  EXPECT_NEAR(press.duration_s, rise + 5 * lag, 1e-12);
  double previous = -1, peak = 0;
  for (double tau = 0; tau <= press.duration_s + 2.0; tau += 1e-3) {
    const planning::SetpointSample s = press.source(tau);
    const control::ImpedanceCommand c = control::impedance_wrench(X_WB, geometry::Twistd::Zero(), s.X_WD, s.V_D, gains);
    // The force the tool exerts along x_D (into the surface): minus the wrench on the tool.
    const double pressing = (c.W_spring_B + c.W_damping_B).tail<3>().dot(X_WB.linear().transpose() * X_WE.linear().col(0));
    const double u = std::min(tau / rise, 1.0);
    const double expected = preload + (f_d - preload) * u * u * (3 - 2 * u);
    ASSERT_NEAR(pressing, expected, 1e-9 * f_d) << "τ " << tau;
    ASSERT_NEAR(s.desired_force_N, expected, 1e-12);
    ASSERT_GE(pressing, previous - 1e-12) << "monotone, τ " << tau;
    previous = pressing;
    peak = std::max(peak, pressing);
  }
  EXPECT_LE(peak, f_d * (1 + 1e-9));
  // D approaches its goal (σ within e⁻⁵ at duration_s) and stays on the geodesic.
  EXPECT_LT((press.source(press.duration_s).X_WD.translation() - goal.translation()).norm(), 0.01 * f_d / k);
  EXPECT_TRUE(press.source(100.0).X_WD.isApprox(goal, 1e-9));
}

TEST(PressRamp, ItsTwistIsTheDerivativeOfItsPose) {
  Posed A = Posed::Identity(), B = Posed::Identity();
  A.translation() = Eigen::Vector3d(1, 0, 1.5);
  B.translation() = Eigen::Vector3d(1.08, 0.01, 1.5);
  B.linear() = geometry::exp_so3(Eigen::Vector3d(0, 0.05, 0.1));
  const SetpointRamp press = make_press_ramp(A, B, 1.0, 0.3, 0.0, 5.0);
  const double h = 1e-6;
  for (const double tau : {0.0, 0.2, 0.5, 0.999, 1.0, 1.001, 1.7, 2.4}) {
    const planning::SetpointSample s = press.source(tau);
    const Posed predicted = s.X_WD * geometry::exp_se3(geometry::Twistd(h * s.V_D));
    EXPECT_TRUE(predicted.isApprox(press.source(tau + h).X_WD, 1e-11)) << "τ " << tau;
  }
  EXPECT_TRUE(press.source(0).X_WD.isApprox(A, 1e-12));
  EXPECT_EQ(press.source(0).V_D, geometry::Twistd::Zero());  // it starts at rest
  EXPECT_THROW((void)make_press_ramp(A, B, 0.0, 0.3, 0, 5), std::invalid_argument);
  EXPECT_THROW((void)make_press_ramp(A, B, 1.0, -0.1, 0, 5), std::invalid_argument);
  EXPECT_THROW((void)make_press_ramp(A, B, 1.0, 0.3, 0, NAN), std::invalid_argument);
  EXPECT_THROW((void)make_press_ramp(A, B, 1.0, 0.3, 6, 5), std::invalid_argument);
  EXPECT_THROW((void)make_press_ramp(A, B, 1.0, 0.3, 0, 0), std::invalid_argument);
}

TEST(SetpointRamp, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const geometry::Posed A = geometry::Posed::Identity();
  geometry::Posed B = A, nan_pose = A, far = A, sheared = A;
  B.translation() = Eigen::Vector3d(0.5, 0, 0);
  nan_pose.translation().z() = kNaN;
  far.translation().x() = kHuge;
  sheared.linear()(0, 2) = 0.1;
  const SetpointRamp ramp = make_setpoint_ramp(A, B, 0.1);
  const SetpointRamp press = make_press_ramp(A, B, 1.0, 0.2, 1.0, 5.0);
  vbic::testing::expect_all_rejected({
      {"pose NaN", [&] { (void)make_setpoint_ramp(nan_pose, B, 0.1); }, "finite rigid"},
      {"pose sheared", [&] { (void)make_setpoint_ramp(A, sheared, 0.1); }, "finite rigid"},
      {"pose 1e300 away", [&] { (void)make_setpoint_ramp(A, far, 0.1); }, "1e6"},
      {"speed 0", [&] { (void)make_setpoint_ramp(A, B, 0.0); }, "speeds"},
      {"speed NaN", [&] { (void)make_setpoint_ramp(A, B, kNaN); }, "speeds"},
      {"angular speed inf", [&] { (void)make_setpoint_ramp(A, B, 0.1, kInf); }, "speeds"},
      {"speed 1e-320 (the duration overflows)", [&] { (void)make_setpoint_ramp(A, B, 1e-320); }, "duration"},
      {"force NaN", [&] { (void)make_setpoint_ramp(A, B, 0.1, 0.5, kNaN); }, "forces"},
      {"ramp source at NaN", [&] { (void)ramp.source(kNaN); }, "trajectory time"},
      {"press pose 1e300", [&] { (void)make_press_ramp(A, far, 1.0, 0.2, 1.0, 5.0); }, "1e6"},
      {"press rise 0", [&] { (void)make_press_ramp(A, B, 0.0, 0.2, 1.0, 5.0); }, "rise_s"},
      {"press rise NaN", [&] { (void)make_press_ramp(A, B, kNaN, 0.2, 1.0, 5.0); }, "rise_s"},
      {"press rise 1e-300 against a 1 s lag (overflows)", [&] { (void)make_press_ramp(A, B, 1e-300, 1.0, 1.0, 5.0); }, "overflows"},
      {"press lag -1", [&] { (void)make_press_ramp(A, B, 1.0, -1.0, 1.0, 5.0); }, "lag_s"},
      {"press lag inf", [&] { (void)make_press_ramp(A, B, 1.0, kInf, 1.0, 5.0); }, "lag_s"},
      {"press forces reversed", [&] { (void)make_press_ramp(A, B, 1.0, 0.2, 5.0, 1.0); }, "force_from_N"},
      {"press force 0", [&] { (void)make_press_ramp(A, B, 1.0, 0.2, 0.0, 0.0); }, "force_to_N"},
      {"press source at inf", [&] { (void)press.source(kInf); }, "trajectory time"},
  });
  EXPECT_TRUE(ramp.source(kHuge).X_WD.isApprox(B));  // far times hold the end
  EXPECT_TRUE(press.source(kHuge).X_WD.matrix().allFinite());
}

}  // namespace
}  // namespace vbic::autonomy
