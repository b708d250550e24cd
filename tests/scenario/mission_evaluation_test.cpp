// The run's metrics against a wall whose distances are known exactly: points at chosen heights
// above it give the chosen median and share within 1 cm; footpoints with tilted normals give the
// chosen RMS and angle; failed footpoints are not measured.
#include "vbic/scenario/mission_evaluation.hpp"

#include "support/test_meshes.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace vbic::scenario {
namespace {

// The wall x = 0 (facing +x), 2 m square, in W as it is in its frame.
const MeshGroundTruth& wall() {
  static const MeshGroundTruth truth(testing::wall_facing_plus_x(2.0, 4), geometry::Posed::Identity());
  return truth;
}

TEST(MissionEvaluation, CloudMedianAndShareWithinACentimetreAreTheDistancesToTheSurface) {
  // Heights 1, 2, …, 15 mm in front of the wall: median 8 mm, 10 of 15 within 1 cm.
  std::vector<Eigen::Vector3d> points;
  for (int k = 1; k <= 15; ++k) points.emplace_back(1e-3 * k, 0.1 * (k % 5) - 0.2, 0.05 * k - 0.4);
  const CloudAccuracy a = evaluate_cloud(points, wall());
  EXPECT_EQ(a.points, 15u);
  EXPECT_NEAR(a.median_m, 0.008, 1e-12);
  EXPECT_NEAR(a.within_1cm, 10.0 / 15.0, 1e-12);
  // Behind the wall counts the same as in front.
  for (Eigen::Vector3d& p : points) p.x() = -p.x();
  EXPECT_NEAR(evaluate_cloud(points, wall()).median_m, 0.008, 1e-12);
  const CloudAccuracy none = evaluate_cloud({}, wall());
  EXPECT_EQ(none.points, 0u);
  EXPECT_TRUE(std::isnan(none.median_m) && std::isnan(none.within_1cm));
  points[3].y() = NAN;
  EXPECT_THROW((void)evaluate_cloud(points, wall()), std::invalid_argument);
}

TEST(MissionEvaluation, FootpointsGiveTheirRmsDistanceAndMeanNormalAngleAndFailedOnesAreSkipped) {
  std::vector<planning::Footpoint> footpoints(4);
  const double tilts_deg[] = {0.0, 2.0, 4.0};
  const double offsets_m[] = {0.001, -0.002, 0.002};
  for (int k = 0; k < 3; ++k) {
    footpoints[k].status = planning::FootpointStatus::ok;
    footpoints[k].p_WF = Eigen::Vector3d(offsets_m[k], 0.3 * k - 0.3, 0.1);
    footpoints[k].n_WF = Eigen::AngleAxisd(tilts_deg[k] * std::numbers::pi / 180, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d::UnitX();
  }
  footpoints[3].status = planning::FootpointStatus::miss;
  footpoints[3].p_WF = Eigen::Vector3d(5.0, 0, 0);  // far off, but not measured
  const FootpointAccuracy a = evaluate_footpoints(footpoints, wall());
  EXPECT_EQ(a.ok, 3);
  EXPECT_NEAR(a.rmse_m, std::sqrt((1e-6 + 4e-6 + 4e-6) / 3), 1e-12);
  EXPECT_NEAR(a.normal_mean_err_deg, 2.0, 1e-9);
  const FootpointAccuracy none = evaluate_footpoints({footpoints[3]}, wall());
  EXPECT_EQ(none.ok, 0);
  EXPECT_TRUE(std::isnan(none.rmse_m) && std::isnan(none.normal_mean_err_deg));
}

}  // namespace
}  // namespace vbic::scenario

// The relative pose error against motions of known error: a trajectory moved as a whole has
// none (the ATE would count it), one that drifts 1 cm/s along x has 1 cm over each second.
namespace vbic::scenario {
namespace {

struct Helix {
  std::vector<double> t;
  std::vector<geometry::Posed> X;
  Helix() {
    for (int k = 0; k <= 100; ++k) {
      const double s = 0.1 * k;  // 10 Hz for 10 s
      geometry::Posed X_k = geometry::Posed::Identity();
      X_k.linear() = Eigen::AngleAxisd(0.3 * s, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      X_k.translation() = Eigen::Vector3d(std::cos(0.3 * s), std::sin(0.3 * s), 0.05 * s);
      t.push_back(s);
      X.push_back(X_k);
    }
  }
};

TEST(RelativePoseError, IsBlindToAWholeTrajectorysOffsetAndMeasuresDrift) {
  const Helix truth;
  geometry::Posed offset = geometry::Posed::Identity();
  offset.linear() = Eigen::AngleAxisd(0.2, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  offset.translation() = Eigen::Vector3d(0.3, -0.1, 0.2);
  std::vector<geometry::Posed> moved, drifting;
  for (std::size_t k = 0; k < truth.X.size(); ++k) {
    moved.push_back(offset * truth.X[k]);
    geometry::Posed d = truth.X[k];
    d.translation().x() += 0.01 * truth.t[k];  // 1 cm/s in W
    drifting.push_back(d);
  }
  const RelativePoseError none = relative_pose_error(truth.t, truth.X, moved, 1.0);
  EXPECT_EQ(none.pairs, 91);  // every pose with one a second later
  EXPECT_LT(none.translation_rmse_m, 1e-12);
  EXPECT_LT(none.rotation_rmse_deg, 1e-9);
  const RelativePoseError drift = relative_pose_error(truth.t, truth.X, drifting, 1.0);
  EXPECT_NEAR(drift.translation_rmse_m, 0.01, 1e-9);  // the 1 cm of W's x over each second, in any frame
  EXPECT_LT(drift.rotation_rmse_deg, 1e-9);
}

TEST(RelativePoseError, RejectsWhatItCannotMeasure) {
  const Helix truth;
  EXPECT_THROW((void)relative_pose_error(truth.t, truth.X, std::span(truth.X).first(10), 1.0), std::invalid_argument);
  EXPECT_THROW((void)relative_pose_error(truth.t, truth.X, truth.X, 0.0), std::invalid_argument);
  std::vector<double> back = truth.t;
  back[5] = 0.0;
  EXPECT_THROW((void)relative_pose_error(back, truth.X, truth.X, 1.0), std::invalid_argument);
  EXPECT_EQ(relative_pose_error(truth.t, truth.X, truth.X, 100.0).pairs, 0);  // no pair that far apart
}

}  // namespace
}  // namespace vbic::scenario
