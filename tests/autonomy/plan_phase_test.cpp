// The plan on a map whose truth is known: a flat wall x_W = 1 facing the vehicle, sampled
// with 0.2 mm of noise. The curve's footpoints lie on it with its normal; what cannot be
// planned on is refused with the status that says why.
#include "vbic/autonomy/plan_phase.hpp"

#include "support/mission_params.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <random>
#include <string>

namespace vbic::autonomy {
namespace {

constexpr double kWallX = 1.0;

geometry::PointCloud wall_cloud(int per_side, double spacing_m) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 2e-4);
  geometry::PointCloud cloud;
  for (int i = 0; i < per_side; ++i) {
    for (int j = 0; j < per_side; ++j) {
      const double y = (i - per_side / 2) * spacing_m, z = 1.5 + (j - per_side / 2) * spacing_m;
      cloud.points.emplace_back(kWallX + noise(rng), y, z);
    }
  }
  return cloud;
}

struct Planner {
  MissionParams params = testing::valid_mission_params();
  robot::MultirotorDescription robot = robot::make_tilted_hexarotor(params.vehicle);
  control::ImpedanceGains gains = interaction_gains(robot, params.gains);
  PlanOutcome plan(const geometry::PointCloud& map) const { return plan_contact(params, robot, gains, map, {}); }
};

TEST(PlanContact, PutsTheFootpointsOnTheWallWithItsNormal) {
  Planner planner;
  const PlanOutcome out = planner.plan(wall_cloud(121, 0.005));
  ASSERT_FALSE(out.failure) << out.failure->message;
  const ContactPlan& plan = out.plan;
  ASSERT_EQ(plan.footpoints.size(), 21u);
  EXPECT_EQ(plan.raw_ok, 21);
  for (const planning::Footpoint& f : plan.footpoints) {
    EXPECT_NEAR(f.p_WF.x(), kWallX, 5e-4);
    const double angle = std::acos(std::clamp(f.n_WF.normalized().dot(-Eigen::Vector3d::UnitX()), -1.0, 1.0));
    EXPECT_LT(angle, 1.0 * std::numbers::pi / 180.0);
  }
  ASSERT_TRUE(plan.trajectory && plan.attitude);
  EXPECT_FALSE(plan.attitude->first_infeasible);
  // 0.2 m at 0.05 m/s with its acceleration ramps: a little more than 4 s.
  EXPECT_GT(plan.trajectory->duration(), 4.0);
  EXPECT_LT(plan.trajectory->duration(), 8.0);
  // The first desired state presses f_d into the wall: its tool axis is the normal's opposite.
  const planning::DesiredState first = plan.trajectory->at(0.0);
  EXPECT_NEAR(first.f_d, planner.params.force_start_N, 1e-12);
  EXPECT_GT((first.X_WD.linear().col(0)).dot(Eigen::Vector3d::UnitX()), 0.999);
}

TEST(PlanContact, TooFewPointsIsNotAMap) {
  Planner planner;
  const PlanOutcome out = planner.plan(wall_cloud(5, 0.01));
  ASSERT_TRUE(out.failure);
  EXPECT_EQ(out.failure->status, PhaseStatus::too_few_map_points);
  EXPECT_TRUE(out.plan.projection.footpoints.empty());
}

TEST(PlanContact, ACurveOffTheMapNamesItsFirstFootpoint) {
  Planner planner;
  planner.params.curve.origin_W.y() = 2.0;  // the wall ends at |y| = 0.3 m
  const PlanOutcome out = planner.plan(wall_cloud(121, 0.005));
  ASSERT_TRUE(out.failure);
  EXPECT_EQ(out.failure->status, PhaseStatus::footpoint_not_ok);
  EXPECT_NE(out.failure->message.find("footpoint 0"), std::string::npos) << out.failure->message;
  EXPECT_FALSE(out.plan.trajectory);
}

TEST(PlanContact, AForceBeyondTheRotorsIsInfeasibleBeforeTheApproach) {
  Planner planner;
  planner.params.force_start_N = planner.params.force_end_N = 60.0;  // six rotors of 12.5 N hold 2.5 kg and cannot press this
  const PlanOutcome out = planner.plan(wall_cloud(121, 0.005));
  ASSERT_TRUE(out.failure);
  EXPECT_EQ(out.failure->status, PhaseStatus::infeasible);
  EXPECT_NE(out.failure->message.find("rotor"), std::string::npos) << out.failure->message;
  ASSERT_TRUE(out.plan.attitude);
  EXPECT_TRUE(out.plan.attitude->first_infeasible);
}

TEST(PlanContact, RejectsInvalidParams) {
  Planner planner;
  planner.params.curve.samples = 0;
  EXPECT_THROW((void)planner.plan(wall_cloud(21, 0.01)), std::invalid_argument);
}

}  // namespace
}  // namespace vbic::autonomy
