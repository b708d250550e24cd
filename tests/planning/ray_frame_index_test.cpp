// The projection's spatial index against brute force (an internal component: src/planning).
#include "../../src/planning/ray_frame_index.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <iterator>
#include <random>

namespace vbic::planning::detail {
namespace {

geometry::PointCloud random_cloud(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  geometry::PointCloud c;
  for (std::size_t i = 0; i < n; ++i) c.points.emplace_back(u(rng), u(rng), 0.3 * u(rng));
  return c;
}

TEST(RayFrameIndex, QueriesMatchBruteForce) {
  const geometry::PointCloud cloud = random_cloud(5000, 4);
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.5, -1).normalized();
  const RayFrameIndex index(cloud, n);
  const Eigen::Matrix3d& R = index.R_RW();
  EXPECT_LT((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT((R.row(2).transpose() - n).norm(), 1e-12);  // z of the ray frame is the direction

  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<int> got;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d q(u(rng), u(rng), u(rng));
    const double radius = 0.02 + 0.2 * (u(rng) + 1);
    // Cylinder: perpendicular distance to the ray through q along the frame's z.
    index.cylinder(q.x(), q.y(), radius, got);
    std::vector<int> want;
    for (std::size_t i = 0; i < index.size(); ++i) {
      if ((index.points()[i] - q).head<2>().norm() <= radius) want.push_back(static_cast<int>(i));
    }
    EXPECT_EQ(got, want);
    // Ball.
    index.ball(q, radius, got);
    want.clear();
    for (std::size_t i = 0; i < index.size(); ++i) {
      if ((index.points()[i] - q).norm() <= radius) want.push_back(static_cast<int>(i));
    }
    EXPECT_EQ(got, want);
    // k nearest, by distance.
    index.nearest(q, 17, 0.01, got);
    std::vector<int> all(index.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    std::stable_sort(all.begin(), all.end(), [&](int a, int b) {
      return (index.points()[static_cast<std::size_t>(a)] - q).norm() < (index.points()[static_cast<std::size_t>(b)] - q).norm();
    });
    ASSERT_EQ(got.size(), 17u);
    for (int k = 0; k < 17; ++k) {
      EXPECT_DOUBLE_EQ((index.points()[static_cast<std::size_t>(got[k])] - q).norm(),
                       (index.points()[static_cast<std::size_t>(all[k])] - q).norm());
    }
  }
}

// A subsample of a ball is a deterministic share of it, drawn by rank: the same point is kept
// in every neighbourhood it falls in, and the returned fraction scales counts back.
TEST(RayFrameIndex, BallSamplesAreNestedSharesOfTheBall) {
  const geometry::PointCloud cloud = random_cloud(200000, 5);
  const RayFrameIndex index(cloud, -Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d q(0.1, -0.2, 0.0);
  for (const double radius : {0.05, 0.2, 0.5}) {
    std::vector<int> all, some;
    index.ball(q, radius, all);
    const double fraction = index.ball_sample(q, radius, 800, some);
    SCOPED_TRACE(radius);
    ASSERT_GT(fraction, 0.0);
    EXPECT_LE(fraction, 1.0);
    EXPECT_TRUE(std::includes(all.begin(), all.end(), some.begin(), some.end()));  // ascending, a subset
    if (all.size() <= 800) {
      EXPECT_EQ(some, all);
      EXPECT_EQ(fraction, 1.0);
    } else {
      EXPECT_GT(some.size(), 400u);
      EXPECT_LT(some.size(), 1200u);
      EXPECT_NEAR(static_cast<double>(some.size()) / fraction, static_cast<double>(all.size()), 0.15 * static_cast<double>(all.size()));
    }
    // A point kept around q is kept around a nearby centre too, if the share there is no smaller.
    std::vector<int> shifted;
    const double fraction_shifted = index.ball_sample(q + Eigen::Vector3d(0.01, 0, 0), radius, 800, shifted);
    if (fraction_shifted >= fraction) {
      std::vector<int> both;
      std::set_intersection(some.begin(), some.end(), shifted.begin(), shifted.end(), std::back_inserter(both));
      std::vector<int> some_in_shifted_ball;
      for (int i : some) {
        if ((index.points()[static_cast<std::size_t>(i)] - q - Eigen::Vector3d(0.01, 0, 0)).norm() <= radius) some_in_shifted_ball.push_back(i);
      }
      EXPECT_EQ(both, some_in_shifted_ball);
    }
  }
  // Each index position maps back to a distinct cloud point.
  std::vector<int> ids(index.size());
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = index.cloud_index(static_cast<int>(i));
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(std::adjacent_find(ids.begin(), ids.end()), ids.end());
  EXPECT_EQ(ids.front(), 0);
  EXPECT_EQ(ids.back(), static_cast<int>(cloud.size()) - 1);
}

// Far outliers sit in the grid's border cells; queries there still find them.
TEST(RayFrameIndex, FindsPointsFarOutsideTheBulk) {
  geometry::PointCloud cloud = random_cloud(20000, 6);
  cloud.points.emplace_back(50.0, -40.0, 0.0);
  cloud.points.emplace_back(-30.0, 80.0, 1.0);
  const RayFrameIndex index(cloud, -Eigen::Vector3d::UnitZ());
  std::vector<int> got;
  for (const auto& p : {cloud.points[20000], cloud.points[20001]}) {
    const Eigen::Vector3d q_R = index.R_RW() * p;
    index.ball(q_R, 0.5, got);
    ASSERT_EQ(got.size(), 1u);
    EXPECT_LT((index.points()[static_cast<std::size_t>(got[0])] - q_R).norm(), 1e-12);
    index.cylinder(q_R.x() + 0.3, q_R.y(), 0.5, got);
    EXPECT_EQ(got.size(), 1u);
  }
  index.cylinder(0, 0, 200.0, got);
  EXPECT_EQ(got.size(), cloud.size());
}

TEST(RayFrameIndex, NearestNeighbourDistanceOnAGrid) {
  geometry::PointCloud grid;
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 30; ++j) grid.points.emplace_back(0.01 * i, 0.01 * j, 0.5);
  const RayFrameIndex index(grid, -Eigen::Vector3d::UnitZ());
  for (int i : {0, 31, 455, 899}) EXPECT_NEAR(index.nearest_neighbour_distance(i), 0.01, 1e-12);
}

}  // namespace
}  // namespace vbic::planning::detail

namespace vbic::planning::detail {
namespace {

// Coordinates far beyond any scene (the public entry points reject them, the index must still
// be defined): squares of 1e200 overflow, and a box near ±1.7e308 is wider than a double. Every
// query must return without a NaN reaching a cell index (a crash or UB before the fix).
TEST(RayFrameIndex, HugeCoordinatesStayDefined) {
  for (const double big : {1e155, 1e200, 1e308, 1.7e308}) {
    geometry::PointCloud cloud;
    for (int i = 0; i < 50; ++i) cloud.points.emplace_back(0.01 * i, 0.02 * (i % 7), 0.0);
    cloud.points.emplace_back(big, -big, 1.0);
    cloud.points.emplace_back(-big, big, -1.0);
    const RayFrameIndex index(cloud, Eigen::Vector3d::UnitZ());
    ASSERT_EQ(index.size(), cloud.size());
    std::vector<int> out;
    for (const double radius : {0.05, 1e10, 1e200, big}) {
      index.cylinder(0.1, 0.05, radius, out);
      EXPECT_LE(out.size(), cloud.size());
      index.ball(Eigen::Vector3d(0.1, 0.05, 0), radius, out);
      EXPECT_LE(out.size(), cloud.size());
      (void)index.ball_sample(Eigen::Vector3d(big, 0, 0), radius, 10, out);
      EXPECT_LE(out.size(), cloud.size());
    }
    index.nearest(Eigen::Vector3d(0, 0, 0), 5, 0.01, out);
    EXPECT_EQ(out.size(), 5u);
    (void)index.neighbour_distances(Eigen::Vector3d(big, big, 0), 8);
  }
}

}  // namespace
}  // namespace vbic::planning::detail
