#include "vbic/scenario/robot_model.hpp"

#include <gtest/gtest.h>

namespace vbic::scenario {
namespace {

TEST(RobotModel, MeshesAreValidAndReachTheRotorsAndTheTip) {
  const robot::MultirotorDescription robot = robot::make_tilted_hexarotor();
  const std::vector<io::TriangleMesh> parts = make_robot_model(robot);
  ASSERT_EQ(parts.size(), 3u);
  for (const io::TriangleMesh& m : parts) EXPECT_NO_THROW(m.validate());
  // Some vertex of the frame at every rotor hub, and the tool reaching the tip.
  for (const robot::Rotor& r : robot.rotors) {
    double best = 1e9;
    for (const Eigen::Vector3f& p : parts[0].positions) best = std::min(best, (p.cast<double>() - r.p_BR).norm());
    EXPECT_LT(best, 0.02);
  }
  double reach = 0;
  for (const Eigen::Vector3f& p : parts[2].positions) reach = std::max(reach, static_cast<double>(p.x()));
  EXPECT_NEAR(reach, robot.tool.X_BE.translation().x() + robot.tool.tip_radius_m, 0.01);
}

}  // namespace
}  // namespace vbic::scenario
