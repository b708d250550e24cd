#include "vbic/geometry/se3.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <unsupported/Eigen/AutoDiff>

#include <numbers>
#include <random>
#include <vector>

namespace vbic::geometry {
namespace {

constexpr double kPi = std::numbers::pi;

// Standard normal entries, drawn in a fixed order (function arguments have none).
template <int N>
Eigen::Vector<double, N> random_normal(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  Eigen::Vector<double, N> x;
  for (int i = 0; i < N; ++i) x(i) = normal(rng);
  return x;
}

// A uniformly random rotation (from a unit quaternion, independent of exp_so3) and a position
// with standard normal coordinates (metres).
Posed random_pose(std::mt19937& rng) {
  const Eigen::Quaterniond q(random_normal<4>(rng));
  const Eigen::Vector3d p = random_normal<3>(rng);
  return make_pose(q.normalized().toRotationMatrix(), p);
}

// Twists whose rotation angle is 0, tiny, across the series switch, random, and near π.
std::vector<Twistd> test_twists(unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<Twistd> out;
  for (const double angle : {0.0, 1e-9, 1e-3 * (1 - 1e-9), 1e-3 * (1 + 1e-9), 1.0, 2.5,
                             kPi - 1e-3, kPi - 1e-7}) {
    for (int i = 0; i < 3; ++i) {
      Twistd t;
      t.head<3>() = angle * random_normal<3>(rng).normalized();
      t.tail<3>() = random_normal<3>(rng);
      out.push_back(t);
    }
  }
  std::uniform_real_distribution<double> angle(0.0, kPi);
  for (int i = 0; i < 50; ++i) {
    const double theta = angle(rng);
    Twistd t;
    t.head<3>() = theta * random_normal<3>(rng).normalized();
    t.tail<3>() = random_normal<3>(rng);
    out.push_back(t);
  }
  return out;
}

double max_abs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

TEST(Se3, HatAndVeeAreInverse) {
  for (const Twistd& t : test_twists(1)) {
    const Eigen::Matrix4d m = hat_se3(t);
    EXPECT_EQ(vee_se3(m), t);
    EXPECT_EQ(m.row(3), Eigen::RowVector4d::Zero());
    EXPECT_EQ(Eigen::Matrix3d(m.topLeftCorner<3, 3>()), hat(t.head<3>()));
  }
}

TEST(Se3, MakePoseAndInverse) {
  std::mt19937 rng(2);
  for (int i = 0; i < 20; ++i) {
    const Posed X_AB = random_pose(rng);
    const Eigen::Vector3d p_B = random_normal<3>(rng);
    EXPECT_LE(max_abs(X_AB * p_B - (X_AB.linear() * p_B + X_AB.translation())), 1e-14);
    EXPECT_LE(max_abs((inverse(X_AB) * X_AB).matrix() - Eigen::Matrix4d::Identity()), 1e-14);
    EXPECT_LE(max_abs(inverse(X_AB).matrix() - X_AB.matrix().inverse()), 1e-13);
  }
}

TEST(Se3, ExpOfAPureTranslationTranslates) {
  const Twistd t = (Twistd() << 0, 0, 0, 1.5, -2, 0.25).finished();
  const Posed X = exp_se3(t);
  EXPECT_EQ(X.linear(), Eigen::Matrix3d::Identity());
  EXPECT_EQ(X.translation(), t.tail<3>());
  EXPECT_EQ(log_se3(X), t);
}

TEST(Se3, LogInvertsExp) {
  for (const Twistd& t : test_twists(3)) {
    EXPECT_LE((log_se3(exp_se3(t)) - t).norm(), 1e-12 * t.norm()) << t.transpose();
    EXPECT_TRUE(is_rotation(exp_se3(t).linear(), 1e-14));
  }
}

TEST(Se3, ExpInvertsLog) {
  std::mt19937 rng(4);
  std::vector<Posed> poses;
  for (int i = 0; i < 100; ++i) poses.push_back(random_pose(rng));
  for (int i = 0; i < 10; ++i) {  // rotation by exactly π: log_so3's ambiguous case
    const Eigen::Vector3d axis = random_normal<3>(rng).normalized();
    poses.push_back(make_pose(Eigen::AngleAxisd(kPi, axis).toRotationMatrix(),
                              Eigen::Vector3d(random_normal<3>(rng))));
  }
  for (const Posed& X : poses) {
    EXPECT_LE(max_abs(exp_se3(log_se3(X)).matrix() - X.matrix()), 1e-13) << X.matrix();
  }
}

TEST(Se3, DerivativeOfExpAtZeroIsHat) {
  // d/dε exp(εT) at ε = 0, by central differences: truncation O(h²|T|³) ≈ 1e-9 for |T| ≲ 10,
  // rounding O(eps/h) ≈ 1e-11.
  constexpr double h = 1e-5;
  for (const Twistd& t : test_twists(5)) {
    const Eigen::Matrix4d numerical =
        (exp_se3(Twistd(h * t)).matrix() - exp_se3(Twistd(-h * t)).matrix()) / (2 * h);
    EXPECT_LE(max_abs(numerical - hat_se3(t)), 1e-8) << t.transpose();
  }
}

TEST(Se3, ConjugationByAPoseIsTheAdjoint) {
  std::mt19937 rng(6);
  for (const Twistd& t : test_twists(6)) {
    const Posed X = random_pose(rng);
    const Eigen::Matrix4d conjugated = (X * exp_se3(t) * inverse(X)).matrix();
    EXPECT_LE(max_abs(exp_se3(Twistd(adjoint(X) * t)).matrix() - conjugated), 1e-12)
        << t.transpose();
    // Also at the Lie algebra level: X T̂ X⁻¹ = (Ad_X T)^.
    EXPECT_LE(max_abs(X.matrix() * hat_se3(t) * inverse(X).matrix() - hat_se3(adjoint(X) * t)),
              1e-13);
  }
}

TEST(Se3, AdjointIsAHomomorphismAndAdjointInverseInvertsIt) {
  std::mt19937 rng(7);
  for (int i = 0; i < 50; ++i) {
    const Posed X = random_pose(rng);
    const Posed Y = random_pose(rng);
    EXPECT_LE(max_abs(adjoint(Posed(X * Y)) - adjoint(X) * adjoint(Y)), 1e-13);
    EXPECT_LE(max_abs(adjoint_inverse(X) * adjoint(X) - Matrix6d::Identity()), 1e-13);
    EXPECT_LE(max_abs(adjoint(X) * adjoint_inverse(X) - Matrix6d::Identity()), 1e-13);
    EXPECT_LE(max_abs(adjoint_inverse(X) - adjoint(inverse(X))), 1e-14);
  }
}

TEST(Se3, FrameChangesMatchTheAdjointAndKeepPowerInvariant) {
  std::mt19937 rng(8);
  for (int i = 0; i < 50; ++i) {
    const Posed X_AB = random_pose(rng);
    const Twistd T_B = random_normal<6>(rng);
    const Wrenchd W_A = random_normal<6>(rng);
    const Twistd T_A = change_twist_frame(X_AB, T_B);
    const Wrenchd W_B = change_wrench_frame(X_AB, W_A);
    EXPECT_LE(max_abs(T_A - adjoint(X_AB) * T_B), 1e-14);
    EXPECT_LE(max_abs(W_B - adjoint(X_AB).transpose() * W_A), 1e-14);
    EXPECT_NEAR(W_B.dot(T_B), W_A.dot(T_A), 1e-13);
    // Back again.
    EXPECT_LE(max_abs(change_twist_frame(inverse(X_AB), T_A) - T_B), 1e-13);
    EXPECT_LE(max_abs(change_wrench_frame(inverse(X_AB), W_B) - W_A), 1e-13);
  }
}

TEST(Se3, FrameChangesOnAWorkedExample) {
  // B sits 1 m along A's x axis, same orientation.
  const Posed X_AB = make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 0, 0));
  // Spinning at 1 rad/s about B's z axis: A's origin, 1 m behind on x, moves at −1 m/s along y.
  const Twistd T_B = (Twistd() << 0, 0, 1, 0, 0, 0).finished();
  EXPECT_EQ(change_twist_frame(X_AB, T_B), (Twistd() << 0, 0, 1, 0, -1, 0).finished());
  // 1 N along z through A's origin has, about B's origin, the moment (−1,0,0) × (0,0,1) = (0,1,0).
  const Wrenchd W_A = (Wrenchd() << 0, 0, 0, 0, 0, 1).finished();
  EXPECT_EQ(change_wrench_frame(X_AB, W_A), (Wrenchd() << 0, 1, 0, 0, 0, 1).finished());
}

TEST(Se3, SmallAdIsTheLieBracket) {
  std::mt19937 rng(9);
  for (int i = 0; i < 50; ++i) {
    const Twistd t1 = random_normal<6>(rng);
    const Twistd t2 = random_normal<6>(rng);
    const Eigen::Matrix4d commutator = hat_se3(t1) * hat_se3(t2) - hat_se3(t2) * hat_se3(t1);
    EXPECT_LE(max_abs(ad(t1) * t2 - vee_se3(commutator)), 1e-14);
    EXPECT_EQ(commutator.row(3), Eigen::RowVector4d::Zero());
  }
}

TEST(Se3, SmallAdIsTheDerivativeOfTheAdjoint) {
  constexpr double h = 1e-5;  // central differences, as above
  std::mt19937 rng(10);
  for (int i = 0; i < 20; ++i) {
    const Twistd t = random_normal<6>(rng);
    const Matrix6d numerical =
        (adjoint(exp_se3(Twistd(h * t))) - adjoint(exp_se3(Twistd(-h * t)))) / (2 * h);
    EXPECT_LE(max_abs(numerical - ad(t)), 1e-8);
  }
}

// Ceres-Jet-style scalars through Eigen::Transform: d/dT log(exp(T)) = I.
TEST(Se3, AutoDiffOfLogOfExpIsTheIdentity) {
  using Ad6 = Eigen::AutoDiffScalar<Eigen::Vector<double, 6>>;
  for (const Twistd& t : test_twists(11)) {
    Twist<Ad6> x;
    for (int i = 0; i < 6; ++i) x(i) = Ad6(t(i), 6, i);
    const Twist<Ad6> y = log_se3(exp_se3(x));
    Matrix6d d;
    for (int i = 0; i < 6; ++i) d.row(i) = y(i).derivatives().transpose();
    EXPECT_LE(max_abs(d - Matrix6d::Identity()), 1e-9) << t.transpose();
  }
}

// se3.hpp validates nothing (see its file comment): non-finite twists and poses give non-finite
// results, never a crash or a hang; callers check poses with is_rotation() where they enter.
TEST(Se3, UncheckedMathsPassNonFiniteInputsThrough) {
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  Twistd t = Twistd::Zero();
  t[0] = kNaN;
  EXPECT_FALSE(exp_se3(t).matrix().allFinite());
  Posed X = Posed::Identity();
  X.translation().x() = kInf;
  EXPECT_FALSE(log_se3(X).allFinite());
  EXPECT_FALSE(inverse(X).matrix().allFinite());
}

}  // namespace
}  // namespace vbic::geometry
