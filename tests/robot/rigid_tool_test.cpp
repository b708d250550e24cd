#include "vbic/robot/rigid_tool.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace vbic::robot
