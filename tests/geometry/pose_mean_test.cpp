#include "vbic/geometry/pose_mean.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cmath>
#include <random>

namespace vbic::geometry {
namespace {

const Posed kPose = make_pose(exp_so3(Eigen::Vector3d(0.3, -1.1, 0.7)), Eigen::Vector3d(1.5, -0.2, 0.9));

TEST(ChordalMean, OfOneSampleIsThatSample) {
  const Posed m = chordal_mean({kPose});
  EXPECT_TRUE(m.matrix().isApprox(kPose.matrix(), 1e-12));
}

TEST(ChordalMean, OfTwoTurnsAboutOneAxisIsTheTurnHalfway) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, -2).normalized();
  const Posed a = kPose * make_pose(exp_so3(Eigen::Vector3d(0.4 * axis)), Eigen::Vector3d(0.1, 0, 0));
  const Posed b = kPose * make_pose(exp_so3(Eigen::Vector3d(-0.4 * axis)), Eigen::Vector3d(-0.1, 0, 0));
  const Posed m = chordal_mean({a, b});
  EXPECT_LT(log_so3(Eigen::Matrix3d(m.linear().transpose() * kPose.linear())).norm(), 1e-12);
  EXPECT_LT((m.translation() - 0.5 * (a.translation() + b.translation())).norm(), 1e-12);
}

// Noise of 1 mrad and 0.2 mm per axis, as the simulated motion capture's: the mean of n samples
// is within a few σ/√n of the pose.
TEST(ChordalMean, AveragesNoiseDownAsOneOverRootN) {
  std::mt19937 rng(7);
  std::normal_distribution<double> angle(0.0, 1e-3), offset(0.0, 2e-4);
  for (const int n : {10, 1000}) {
    std::vector<Posed> samples;
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d w(angle(rng), angle(rng), angle(rng)), d(offset(rng), offset(rng), offset(rng));
      samples.push_back(make_pose(Eigen::Matrix3d(kPose.linear() * exp_so3(w)), Eigen::Vector3d(kPose.translation() + d)));
    }
    const Posed m = chordal_mean(samples);
    const double root_n = std::sqrt(static_cast<double>(n));
    EXPECT_LT(log_so3(Eigen::Matrix3d(kPose.linear().transpose() * m.linear())).norm(), 4.0 * 1e-3 * std::sqrt(3.0) / root_n) << n;
    EXPECT_LT((m.translation() - kPose.translation()).norm(), 4.0 * 2e-4 * std::sqrt(3.0) / root_n) << n;
    EXPECT_TRUE(is_rotation(Eigen::Matrix3d(m.linear()))) << n;
  }
}

TEST(ChordalMean, RejectsWhatHasNoMean) {
  EXPECT_THROW(chordal_mean({}), std::invalid_argument);
  Posed bad = kPose;
  bad.translation().x() = NAN;
  EXPECT_THROW(chordal_mean({kPose, bad}), std::invalid_argument);
  // Half turns about three orthogonal axes and the identity: their rotation matrices sum to zero.
  const double pi = 3.14159265358979323846;
  const std::vector<Posed> spread = {Posed::Identity(), make_pose(exp_so3(Eigen::Vector3d(pi, 0, 0)), Eigen::Vector3d::Zero()),
                                     make_pose(exp_so3(Eigen::Vector3d(0, pi, 0)), Eigen::Vector3d::Zero()),
                                     make_pose(exp_so3(Eigen::Vector3d(0, 0, pi)), Eigen::Vector3d::Zero())};
  EXPECT_THROW(chordal_mean(spread), std::invalid_argument);
}

TEST(ChordalMean, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const auto at = [](double x) {
    Posed X = Posed::Identity();
    X.translation().x() = x;
    return X;
  };
  Posed nan_rotation = Posed::Identity();
  nan_rotation.linear()(0, 1) = kNaN;
  Posed zero_rotation = Posed::Identity();
  zero_rotation.linear().setZero();
  vbic::testing::expect_all_rejected({
      {"no samples", [] { (void)chordal_mean({}); }, "no samples"},
      {"NaN position", [&] { (void)chordal_mean({at(0), at(kNaN)}); }, "sample 1"},
      {"inf position", [&] { (void)chordal_mean({at(kInf)}); }, "sample 0"},
      {"NaN rotation", [&] { (void)chordal_mean({at(0), nan_rotation}); }, "sample 1"},
      {"1e300 positions (their sum overflows)", [&] { (void)chordal_mean({at(kHuge), at(1.7e308), at(1.7e308)}); }, "sample 0"},
      {"zero rotation", [&] { (void)chordal_mean({zero_rotation}); }, "spread"},
  });
}

}  // namespace
}  // namespace vbic::geometry
