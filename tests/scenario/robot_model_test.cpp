#include "vbic/scenario/robot_model.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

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

TEST(RobotModel, RejectsEmptyNonFiniteAndHugeInputs) {
  robot::MultirotorDescription far = robot::make_tilted_hexarotor();
  far.rotors[2].p_BR.x() = 1e300;  // a valid description, but no float mesh can hold it
  robot::MultirotorDescription invalid = robot::make_tilted_hexarotor();
  invalid.rotors.clear();
  robot::MultirotorDescription huge_tip = robot::make_tilted_hexarotor();
  huge_tip.tool.tip_radius_m = 1e300;
  vbic::testing::expect_all_rejected({
      {"invalid description", [&] { (void)make_robot_model(invalid); }, "rotor"},
      {"rotor 1e300 away", [&] { (void)make_robot_model(far); }, "rotor 2"},
      {"tip of radius 1e300", [&] { (void)make_robot_model(huge_tip); }, "tip"},
  });
  // A rotor at the hub has no arm to draw: the meshes stay valid (no NaN axis).
  robot::MultirotorDescription hub = robot::make_tilted_hexarotor();
  hub.rotors[0].p_BR.setZero();
  for (const io::TriangleMesh& m : make_robot_model(hub)) EXPECT_NO_THROW(m.validate());
}

}  // namespace
}  // namespace vbic::scenario
