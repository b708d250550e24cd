// The spatial spring against its defining properties: power balance W·T = −dV/dt by numerical
// differentiation, V ≥ 0 with zero only at the identity, and the linear spring near it.
#include "vbic/control/spatial_spring.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <Eigen/Geometry>

#include <random>

namespace vbic::control {
namespace {

using geometry::Posed;

Posed random_pose(std::mt19937_64& rng, double scale) {
  std::normal_distribution<double> n(0.0, 1.0);
  geometry::Twistd T;
  for (int i = 0; i < 6; ++i) T[i] = scale * n(rng);
  return geometry::exp_se3(T);
}

Eigen::Matrix3d random_spd(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  Eigen::Matrix3d A;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) A(i, j) = u(rng) - 0.5 * (lo + hi);
  Eigen::Matrix3d R = Eigen::HouseholderQR<Eigen::Matrix3d>(A).householderQ();
  return R * Eigen::Vector3d(u(rng), u(rng), u(rng)).asDiagonal() * R.transpose();
}

TEST(SpatialSpring, PowerBalancesTheEnergyRate) {
  std::mt19937_64 rng(21);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    SpringStiffness k;
    k.K_t = random_spd(rng, 50, 800);
    k.K_o = random_spd(rng, 0.5, 10);
    if (trial % 2) {  // with a symmetric coupling term too
      const Eigen::Matrix3d C = random_spd(rng, 1, 5);
      k.K_c = C;
    }
    const Posed X = random_pose(rng, 0.8);
    geometry::Twistd T;
    for (int i = 0; i < 6; ++i) T[i] = n(rng);
    // d/dε V(X exp(ε T̂)) at 0, central differences: T is E's twist relative to D, in E.
    const double h = 1e-6;
    const double dV = (spring_energy(Posed(X * geometry::exp_se3(geometry::Twistd(h * T))), k) -
                       spring_energy(Posed(X * geometry::exp_se3(geometry::Twistd(-h * T))), k)) /
                      (2 * h);
    const geometry::Wrenchd W = spring_wrench(X, k);
    EXPECT_NEAR(W.dot(T), -dV, 1e-5 * (1.0 + std::abs(dV))) << "trial " << trial;
  }
}

TEST(SpatialSpring, EnergyIsPositiveAwayFromTheIdentity) {
  std::mt19937_64 rng(5);
  const SpringStiffness k = SpringStiffness::diagonal({500, 300, 300}, {4, 4, 2});
  EXPECT_NEAR(spring_energy(Posed::Identity(), k), 0.0, 1e-12);
  EXPECT_LT(spring_wrench(Posed::Identity(), k).norm(), 1e-12);
  for (int trial = 0; trial < 500; ++trial) {
    const Posed X = random_pose(rng, 0.5);
    EXPECT_GT(spring_energy(X, k), 0.0);
  }
}

TEST(SpatialSpring, IsALinearSpringNearTheIdentity) {
  const SpringStiffness k = SpringStiffness::diagonal({500, 200, 100}, {4, 3, 2});
  const Eigen::Vector3d xi(1e-4, -2e-4, 3e-4);
  const Posed X = geometry::make_pose(Eigen::Matrix3d::Identity(), xi);
  const geometry::Wrenchd W = spring_wrench(X, k);
  EXPECT_LT((W.tail<3>() + k.K_t * xi).norm(), 5.0 * 500.0 * xi.squaredNorm());  // f = −K_t ξ to first order
  EXPECT_NEAR(spring_energy(X, k), 0.5 * xi.dot(k.K_t * xi), 1e-12);
  const Eigen::Vector3d theta(1e-4, 2e-4, -1e-4);
  const Posed Xr = geometry::make_pose(geometry::exp_so3(theta), Eigen::Vector3d::Zero());
  // m = −K_o θ up to second-order terms, of size ~ |K_o| |θ|².
  EXPECT_LT((spring_wrench(Xr, k).head<3>() + k.K_o * theta).norm(), 5.0 * 4.0 * theta.squaredNorm());
  EXPECT_NEAR(spring_energy(Xr, k), 0.5 * theta.dot(k.K_o * theta), 1e-9 * theta.squaredNorm() + 1e-14);
}

TEST(SpatialSpring, RejectsInvalidStiffness) {
  SpringStiffness k;
  k.K_t(0, 1) = 1;  // not symmetric
  EXPECT_THROW(k.validate(), std::invalid_argument);
  EXPECT_THROW(SpringStiffness::diagonal({-1, 1, 1}, {1, 1, 1}), std::invalid_argument);
  EXPECT_THROW(SpringStiffness::diagonal({1, std::nan(""), 1}, {1, 1, 1}), std::invalid_argument);
}

TEST(SpatialSpring, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const auto stiffness_with = [](auto change) {
    return [=] {
      SpringStiffness k = SpringStiffness::diagonal({1, 2, 3}, {4, 5, 6});
      change(k);
      k.validate();
    };
  };
  vbic::testing::expect_all_rejected({
      {"diagonal NaN", [] { (void)SpringStiffness::diagonal({kNaN, 1, 1}, {1, 1, 1}); }, "K_t"},
      {"diagonal inf", [] { (void)SpringStiffness::diagonal({1, 1, 1}, {1, kInf, 1}); }, "K_o"},
      {"diagonal negative", [] { (void)SpringStiffness::diagonal({1, -1, 1}, {1, 1, 1}); }, "K_t"},
      {"K_c NaN", stiffness_with([](auto& k) { k.K_c(0, 1) = kNaN; }), "K_c"},
      {"K_o asymmetric", stiffness_with([](auto& k) { k.K_o(0, 1) = 1; }), "K_o"},
  });
}

}  // namespace
}  // namespace vbic::control
