// The plan on a map whose truth is known: a flat wall x_W = 1 facing the vehicle, sampled
// with 0.2 mm of noise. The curve's footpoints lie on it with its normal; what cannot be
// planned on is refused with the status that says why.
#include "vbic/autonomy/plan_phase.hpp"

#include "support/mission_params.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

namespace vbic::autonomy {
namespace {

constexpr double kWallX = 1.0;

geometry::PointCloud wall_cloud(int per_side, double spacing_m, double noise_m = 2e-4) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, noise_m);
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
  PlanOutcome plan(const geometry::PointCloud& map, const geometry::PointCloud& dense = {}) const {
    return plan_contact(params, robot, gains, map, dense);
  }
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

TEST(PlanContact, UncertainNormalsAskForACloserLookAndTakeTheDenseCloudsWhereSurer) {
  Planner planner;
  planner.params.curve.max_normal_sigma_deg = 0.5;
  const double bound_rad = 0.5 * std::numbers::pi / 180.0;
  const geometry::PointCloud rough = wall_cloud(61, 0.01, 3e-3);  // a map of 3 mm noise, 1 cm apart
  const PlanOutcome alone = planner.plan(rough);
  ASSERT_FALSE(alone.failure) << alone.failure->message;
  const planning::CurveProjection& p = alone.plan.projection;
  ASSERT_GT(p.uncertain, 0) << "the rough map must leave some normals unsure for the test to mean anything";
  // Without a dense cloud to take them from, each run of unsure normals asks for a look at its
  // middle footpoint, on the wall.
  ASSERT_FALSE(alone.plan.uncertain_points_W.empty());
  EXPECT_LE(alone.plan.uncertain_points_W.size(), 3u);
  for (const Eigen::Vector3d& q : alone.plan.uncertain_points_W) {
    EXPECT_NEAR(q.x(), kWallX, 0.01);
    bool is_unsure_footpoint = false;
    for (const planning::Footpoint& f : p.footpoints) is_unsure_footpoint |= f.p_WF == q && f.normal_sigma_rad > bound_rad;
    EXPECT_TRUE(is_unsure_footpoint);
  }
  // With a fine dense cloud beside it, the unsure normals come from there and are truer.
  const PlanOutcome with_dense = planner.plan(rough, wall_cloud(301, 0.002));
  ASSERT_FALSE(with_dense.failure) << with_dense.failure->message;
  const planning::CurveProjection& q = with_dense.plan.projection;
  EXPECT_GT(q.surer_from_fallback, 0);
  EXPECT_LT(q.uncertain, p.uncertain);
  EXPECT_EQ(with_dense.plan.uncertain_points_W.empty(), q.uncertain == 0);
  double error_alone = 0.0, error_with_dense = 0.0;  // of the normals replaced
  for (std::size_t k = 0; k < p.footpoints.size(); ++k) {
    if (q.footpoints[k].n_WF == p.footpoints[k].n_WF) continue;
    const auto angle = [](const planning::Footpoint& f) {
      return std::acos(std::clamp(f.n_WF.normalized().dot(-Eigen::Vector3d::UnitX()), -1.0, 1.0));
    };
    error_alone += angle(p.footpoints[k]);
    error_with_dense += angle(q.footpoints[k]);
  }
  EXPECT_LT(error_with_dense, 0.5 * error_alone);
  // Off without a dense cloud in the mission: no closer look is asked.
  planner.params.dense_cloud = false;
  EXPECT_TRUE(planner.plan(rough).plan.uncertain_points_W.empty());
}

TEST(PlanContact, RejectsInvalidParams) {
  Planner planner;
  planner.params.curve.samples = 0;
  EXPECT_THROW((void)planner.plan(wall_cloud(21, 0.01)), std::invalid_argument);
}

}  // namespace
}  // namespace vbic::autonomy
