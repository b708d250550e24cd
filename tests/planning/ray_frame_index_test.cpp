// The projection's spatial index against brute force (an internal component: src/planning).
#include "../../src/planning/ray_frame_index.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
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

TEST(RayFrameIndex, NearestNeighbourDistanceOnAGrid) {
  geometry::PointCloud grid;
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 30; ++j) grid.points.emplace_back(0.01 * i, 0.01 * j, 0.5);
  const RayFrameIndex index(grid, -Eigen::Vector3d::UnitZ());
  for (int i : {0, 31, 455, 899}) EXPECT_NEAR(index.nearest_neighbour_distance(i), 0.01, 1e-12);
}

}  // namespace
}  // namespace vbic::planning::detail
