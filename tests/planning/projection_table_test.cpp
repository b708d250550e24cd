#include "vbic/planning/projection_table.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace vbic::planning {
namespace {

TEST(ProjectionTable, WritesOneRowPerSampleWithNanWhereThereIsNoFootpoint) {
  Footpoint hit;
  hit.status = FootpointStatus::ok;
  hit.p_WF = Eigen::Vector3d(1, 2, 3);
  hit.n_WF = Eigen::Vector3d(0, 0, 1);
  Footpoint miss;
  miss.status = FootpointStatus::miss;
  miss.p_WF = Eigen::Vector3d::Constant(NAN);
  miss.n_WF = Eigen::Vector3d::Constant(NAN);
  std::ostringstream out;
  write_projection_table(out, {0.0, 0.5}, {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.25, 0, 0)}, {hit, miss});
  EXPECT_EQ(out.str(),
            "k,theta,des_x,des_y,des_z,foot_x,foot_y,foot_z,normal_x,normal_y,normal_z,status\n"
            "0,0,0,0,0,1,2,3,0,0,1,ok\n"
            "1,0.5,0.25,0,0,nan,nan,nan,nan,nan,nan," + std::string(to_string(FootpointStatus::miss)) + "\n");
  EXPECT_THROW(write_projection_table(out, {0.0}, {}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace vbic::planning
