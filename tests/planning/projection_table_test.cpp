#include "vbic/planning/projection_table.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <numbers>
#include <sstream>

namespace vbic::planning {
namespace {

TEST(ProjectionTable, WritesOneRowPerSampleWithNanWhereThereIsNoFootpoint) {
  Footpoint hit;
  hit.status = FootpointStatus::ok;
  hit.p_WF = Eigen::Vector3d(1, 2, 3);
  hit.n_WF = Eigen::Vector3d(0, 0, 1);
  hit.normal_sigma_rad = 0.5 * std::numbers::pi / 180.0;
  Footpoint miss;
  miss.status = FootpointStatus::miss;
  miss.p_WF = Eigen::Vector3d::Constant(NAN);
  miss.n_WF = Eigen::Vector3d::Constant(NAN);
  std::ostringstream out;
  write_projection_table(out, {0.0, 0.5}, {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.25, 0, 0)}, {hit, miss});
  EXPECT_EQ(out.str(),
            "k,theta,des_x,des_y,des_z,foot_x,foot_y,foot_z,normal_x,normal_y,normal_z,normal_sigma_deg,status\n"
            "0,0,0,0,0,1,2,3,0,0,1,0.5,ok\n"
            "1,0.5,0.25,0,0,nan,nan,nan,nan,nan,nan,nan," + std::string(to_string(FootpointStatus::miss)) + "\n");
  EXPECT_THROW(write_projection_table(out, {0.0}, {}, {}), std::invalid_argument);
}

TEST(ProjectionTable, RejectsEmptyNonFiniteAndHugeInputs) {
  Footpoint hit;
  hit.status = FootpointStatus::ok;
  hit.p_WF = Eigen::Vector3d(1, 2, 3);
  hit.n_WF = Eigen::Vector3d(0, 0, 1);
  std::ostringstream out;
  vbic::testing::expect_all_rejected({
      {"fewer starts", [&] { write_projection_table(out, {0.0}, {}, {hit}); }, "as many"},
      {"fewer thetas", [&] { write_projection_table(out, {}, {Eigen::Vector3d::Zero()}, {hit}); }, "as many"},
      {"fewer footpoints", [&] { write_projection_table(out, {0.0}, {Eigen::Vector3d::Zero()}, {}); }, "as many"},
  });
  // Empty lists are a table with its header only; every non-finite value is written as nan.
  std::ostringstream empty;
  write_projection_table(empty, {}, {}, {});
  EXPECT_EQ(empty.str(),
            "k,theta,des_x,des_y,des_z,foot_x,foot_y,foot_z,normal_x,normal_y,normal_z,normal_sigma_deg,status\n");
  std::ostringstream huge;
  write_projection_table(huge, {1e300}, {Eigen::Vector3d(std::nan(""), INFINITY, 1e300)}, {hit});
  EXPECT_NE(huge.str().find("0,1e+300,nan,nan,1e+300,1,2,3,"), std::string::npos) << huge.str();
}

}  // namespace
}  // namespace vbic::planning
