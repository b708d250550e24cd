#include "vbic/scenario/mesh_ground_truth.hpp"

#include <gtest/gtest.h>

#include <random>

namespace vbic::scenario {
namespace {

// A unit square in z = 0 of two triangles, placed 1 m up and turned 90° about x.
TEST(MeshGroundTruth, ClosestPointsMatchTheGeometryInsideOnEdgesAndAtCorners) {
  io::TriangleMesh square;
  square.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  square.triangles = {{0, 1, 2}, {0, 2, 3}};
  geometry::Posed X_WT = geometry::Posed::Identity();
  X_WT.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  X_WT.translation() = Eigen::Vector3d(0, 0, 1);
  const MeshGroundTruth truth(square, X_WT);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-0.5, 1.5);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d p_T(u(rng), u(rng), u(rng) - 0.5);
    // Exact: clamp onto the square in its own frame.
    const Eigen::Vector3d q_T(std::clamp(p_T.x(), 0.0, 1.0), std::clamp(p_T.y(), 0.0, 1.0), 0.0);
    const ClosestPoint c = truth.closest(X_WT * p_T);
    EXPECT_NEAR(c.distance_m, (p_T - q_T).norm(), 1e-12) << k;
    EXPECT_LT((c.p_W - X_WT * q_T).norm(), 1e-12) << k;
    EXPECT_NEAR(std::abs(c.n_W.dot(X_WT.linear() * Eigen::Vector3d::UnitZ())), 1.0, 1e-12);
  }
  EXPECT_THROW((void)truth.closest(Eigen::Vector3d::Constant(NAN)), std::invalid_argument);
}

}  // namespace
}  // namespace vbic::scenario
