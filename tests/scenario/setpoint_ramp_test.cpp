#include "vbic/scenario/setpoint_ramp.hpp"

#include "vbic/geometry/so3.hpp"

#include <gtest/gtest.h>

namespace vbic::scenario {
namespace {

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
  const SetpointSample s = ramp.source(tau);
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

}  // namespace
}  // namespace vbic::scenario
