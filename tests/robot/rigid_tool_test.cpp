#include "vbic/robot/rigid_tool.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

namespace vbic::robot {
namespace {

TEST(RigidTool, ForwardBoomPutsTheTipCentreBehindE) {
  const RigidTool tool = make_forward_boom(0.55, 0.005);
  EXPECT_TRUE(tool.X_BE.translation().isApprox(Eigen::Vector3d(0.55, 0, 0)));
  EXPECT_TRUE(tool.X_BE.linear().isIdentity());
  // E is the tip's foremost point: the sphere's centre is one radius back along x_E.
  EXPECT_TRUE(tool.p_B_tip_centre().isApprox(Eigen::Vector3d(0.545, 0, 0)));
}

TEST(RigidTool, RejectsBadGeometry) {
  EXPECT_THROW((void)make_forward_boom(0.0), std::invalid_argument);
  EXPECT_THROW((void)make_forward_boom(0.5, -1.0), std::invalid_argument);
  RigidTool tool;
  tool.X_BE.linear() *= 2.0;
  EXPECT_THROW(tool.validate(), std::invalid_argument);
}

TEST(RigidTool, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  RigidTool sheared;
  sheared.X_BE.linear()(0, 1) = 0.5;
  RigidTool nan_pose;
  nan_pose.X_BE.translation().y() = kNaN;
  RigidTool nan_radius;
  nan_radius.tip_radius_m = kNaN;
  vbic::testing::expect_all_rejected({
      {"length NaN", [] { (void)make_forward_boom(kNaN); }, "length_m"},
      {"length inf", [] { (void)make_forward_boom(kInf); }, "length_m"},
      {"length 0", [] { (void)make_forward_boom(0.0); }, "length_m"},
      {"length -1", [] { (void)make_forward_boom(-1.0); }, "length_m"},
      {"radius NaN", [] { (void)make_forward_boom(0.5, kNaN); }, "tip_radius_m"},
      {"radius inf", [] { (void)make_forward_boom(0.5, kInf); }, "tip_radius_m"},
      {"radius -1", [] { (void)make_forward_boom(0.5, -1.0); }, "tip_radius_m"},
      {"sheared X_BE", [&] { sheared.validate(); }, "X_BE"},
      {"NaN X_BE", [&] { nan_pose.validate(); }, "X_BE"},
      {"NaN radius", [&] { nan_radius.validate(); }, "tip_radius_m"},
  });
}

}  // namespace
}  // namespace vbic::robot
