#include "vbic/geometry/so3.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <Eigen/Geometry>
#include <unsupported/Eigen/AutoDiff>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace vbic::geometry {
namespace {

constexpr double kPi = std::numbers::pi;

// Angles through every branch: the series (θ < 1e-3) and the closed forms on both sides of
// their switch, and the near-π branch of log_so3 (θ > 2π/3) on both sides of its switch.
const std::vector<double> kAngles = {
    1e-9, 1e-6, 1e-3 * (1 - 1e-9), 1e-3 * (1 + 1e-9), 0.1, 1.0, 2.0,
    2 * kPi / 3 - 1e-9, 2 * kPi / 3 + 1e-9, 3.0, kPi - 1e-3, kPi - 1e-7};

// Standard normal entries, drawn in a fixed order (function arguments have none).
template <int N>
Eigen::Vector<double, N> random_normal(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  Eigen::Vector<double, N> x;
  for (int i = 0; i < N; ++i) x(i) = normal(rng);
  return x;
}

Eigen::Vector3d random_unit(std::mt19937& rng) { return random_normal<3>(rng).normalized(); }

// Each of kAngles about three random axes, then random rotation vectors with θ ∈ [0, π).
std::vector<Eigen::Vector3d> rotation_vectors(unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<Eigen::Vector3d> out;
  for (const double angle : kAngles) {
    for (int i = 0; i < 3; ++i) out.push_back(angle * random_unit(rng));
  }
  std::uniform_real_distribution<double> angle(0.0, kPi);
  for (int i = 0; i < 100; ++i) {
    const double theta = angle(rng);
    out.push_back(theta * random_unit(rng));
  }
  return out;
}

double max_abs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

TEST(So3, HatIsTheCrossProductAndVeeInvertsIt) {
  std::mt19937 rng(1);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d w = random_normal<3>(rng);
    const Eigen::Vector3d x = random_normal<3>(rng);
    EXPECT_LE(max_abs(hat(w) * x - w.cross(x)), 1e-15);
    EXPECT_EQ(hat(w).transpose(), -hat(w));
    EXPECT_EQ(vee(hat(w)), w);  // exact: (w − (−w)) / 2 = w in floating point
    EXPECT_EQ(hat(vee(hat(w))), hat(w));
  }
}

TEST(So3, AsIsTheSkewPart) {
  std::mt19937 rng(2);
  const Eigen::Matrix3d a = random_normal<9>(rng).reshaped(3, 3);
  const Eigen::Matrix3d s = as(a);
  EXPECT_EQ(s.transpose(), -s);
  EXPECT_LE(max_abs(s + (a + a.transpose()) / 2 - a), 1e-15);
  EXPECT_EQ(vee(a), vee(s));
  EXPECT_EQ(hat(vee(a)), s);
}

TEST(So3, ExpMatchesAngleAxisAtEveryAngle) {
  EXPECT_EQ(exp_so3(Eigen::Vector3d::Zero().eval()), Eigen::Matrix3d::Identity());
  for (const Eigen::Vector3d& w : rotation_vectors(3)) {
    const Eigen::Matrix3d expected = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    EXPECT_LE(max_abs(exp_so3(w) - expected), 1e-14) << w.transpose();
    EXPECT_TRUE(is_rotation(exp_so3(w), 1e-14));
  }
  // Long rotation vectors wrap around.
  const Eigen::Vector3d axis = Eigen::Vector3d(1, -2, 3).normalized();
  EXPECT_LE(max_abs(exp_so3(Eigen::Vector3d((0.5 + 4 * kPi) * axis)) -
                    exp_so3(Eigen::Vector3d(0.5 * axis))),
            1e-14);
}

TEST(So3, LogInvertsExpNearZeroNearPiAndAtRandom) {
  for (const Eigen::Vector3d& w : rotation_vectors(4)) {
    // Relative: at θ = 1e-9 an absolute 1e-9 would accept any answer.
    EXPECT_LE((log_so3(exp_so3(w)) - w).norm(), 1e-13 * w.norm()) << w.transpose();
  }
  EXPECT_EQ(log_so3(Eigen::Matrix3d::Identity()), Eigen::Vector3d::Zero());
}

TEST(So3, ExpInvertsLog) {
  std::mt19937 rng(5);
  std::vector<Eigen::Matrix3d> rotations = {Eigen::Matrix3d::Identity()};
  for (int i = 0; i < 100; ++i) {  // independent of exp_so3: uniformly random unit quaternions
    const Eigen::Quaterniond q(random_normal<4>(rng));  // coefficients (x, y, z, w)
    rotations.push_back(q.normalized().toRotationMatrix());
  }
  for (int i = 0; i < 10; ++i) {  // exactly π, where the skew part vanishes
    rotations.push_back(Eigen::AngleAxisd(kPi, random_unit(rng)).toRotationMatrix());
  }
  for (const Eigen::Matrix3d& r : rotations) {
    const Eigen::Vector3d w = log_so3(r);
    EXPECT_LE(w.norm(), kPi + 1e-15);
    EXPECT_LE(max_abs(exp_so3(w) - r), 1e-14) << r;
  }
}

TEST(So3, LogAtPiIsPiTimesTheAxisUpToSign) {
  std::mt19937 rng(6);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d u = random_unit(rng);
    const Eigen::Vector3d w = log_so3(Eigen::AngleAxisd(kPi, u).toRotationMatrix());
    EXPECT_LE(std::min((w - kPi * u).norm(), (w + kPi * u).norm()), 1e-14) << u.transpose();
  }
}

TEST(So3, IsRotationRejectsWhatIsNotARotation) {
  const Eigen::Matrix3d r = exp_so3(Eigen::Vector3d(0.3, -0.2, 1.1));
  EXPECT_TRUE(is_rotation(r));
  EXPECT_TRUE(is_rotation(Eigen::MatrixXd(r)));
  EXPECT_FALSE(is_rotation(Eigen::Matrix3d(-r)));  // det −1
  EXPECT_FALSE(is_rotation(Eigen::Matrix3d(1.001 * r)));
  Eigen::Matrix3d nan = r;
  nan(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(is_rotation(nan));
  EXPECT_FALSE(is_rotation(Eigen::MatrixXd::Identity(4, 4)));
  EXPECT_TRUE(is_rotation(Eigen::Matrix3f(r.cast<float>()), 1e-6));
}

// Central differences with step h: truncation O(h²) ≈ 1e-10, rounding O(eps/h) ≈ 1e-11.
constexpr double kStep = 1e-5;
constexpr double kFiniteDifferenceTolerance = 1e-8;

TEST(So3, RightJacobianMatchesCentralDifferences) {
  std::vector<Eigen::Vector3d> ws = rotation_vectors(7);
  ws.push_back(Eigen::Vector3d::Zero());
  for (const Eigen::Vector3d& w : ws) {
    const Eigen::Matrix3d r_inv = exp_so3(w).transpose();
    Eigen::Matrix3d numerical;
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d d = kStep * Eigen::Vector3d::Unit(j);
      numerical.col(j) = (log_so3(r_inv * exp_so3(Eigen::Vector3d(w + d))) -
                          log_so3(r_inv * exp_so3(Eigen::Vector3d(w - d)))) /
                         (2 * kStep);
    }
    EXPECT_LE(max_abs(right_jacobian_so3(w) - numerical), kFiniteDifferenceTolerance)
        << w.transpose();
  }
}

TEST(So3, LeftJacobianMatchesCentralDifferencesAndIsTheTranspose) {
  for (const Eigen::Vector3d& w : rotation_vectors(8)) {
    const Eigen::Matrix3d r_inv = exp_so3(w).transpose();
    Eigen::Matrix3d numerical;
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d d = kStep * Eigen::Vector3d::Unit(j);
      numerical.col(j) = (log_so3(exp_so3(Eigen::Vector3d(w + d)) * r_inv) -
                          log_so3(exp_so3(Eigen::Vector3d(w - d)) * r_inv)) /
                         (2 * kStep);
    }
    const Eigen::Matrix3d j_l = left_jacobian_so3(w);
    EXPECT_LE(max_abs(j_l - numerical), kFiniteDifferenceTolerance) << w.transpose();
    EXPECT_LE(max_abs(j_l - right_jacobian_so3(w).transpose()), 1e-15);
    EXPECT_LE(max_abs(j_l - right_jacobian_so3(Eigen::Vector3d(-w))), 1e-15);
  }
}

TEST(So3, InverseJacobiansInvert) {
  std::vector<Eigen::Vector3d> ws = rotation_vectors(9);
  ws.push_back(Eigen::Vector3d::Zero());
  ws.push_back(Eigen::Vector3d(kPi, 0, 0));  // finite at π (singular only at 2π)
  ws.push_back(Eigen::Vector3d(0, 4.0, 3.0));  // θ = 5
  const Eigen::Matrix3d identity = Eigen::Matrix3d::Identity();
  for (const Eigen::Vector3d& w : ws) {
    EXPECT_LE(max_abs(right_jacobian_inverse_so3(w) * right_jacobian_so3(w) - identity), 1e-13)
        << w.transpose();
    EXPECT_LE(max_abs(right_jacobian_so3(w) * right_jacobian_inverse_so3(w) - identity), 1e-13);
    EXPECT_LE(max_abs(left_jacobian_inverse_so3(w) * left_jacobian_so3(w) - identity), 1e-13);
  }
}

// The coefficients on both sides of the series switch against the closed forms in extended
// precision, whose cancellation there costs ≲ 2e-12 relative. Below the switch the series must
// match to that; the θ² terms alone move them by ~1e-8. Above it the closed forms in double lose
// up to ~12 eps/θ² ≈ 3e-9 (the bound in so3.hpp), which is why the switch sits at θ = 1e-3.
TEST(So3, CoefficientsMatchTheClosedFormsAroundTheSeriesSwitch) {
  if (std::numeric_limits<long double>::digits < 64) GTEST_SKIP() << "needs extended precision";
  struct Case {
    double theta_sq;
    double relative_tolerance;
  };
  for (const auto [theta_sq, relative_tolerance] :
       {Case{detail::kSmallAngleSq * (1 - 1e-9), 1e-11}, Case{detail::kSmallAngleSq, 1e-8}}) {
    const long double t = std::sqrt(static_cast<long double>(theta_sq));
    const long double a = std::sin(t) / t;
    const long double b = (1 - std::cos(t)) / (t * t);
    const long double c = (t - std::sin(t)) / (t * t * t);
    const long double d = 1 / (t * t) - std::cos(t / 2) / (2 * t * std::sin(t / 2));
    const detail::So3Coefficients<double> k = detail::so3_coefficients(theta_sq);
    EXPECT_NEAR(k.a / static_cast<double>(a), 1.0, relative_tolerance);
    EXPECT_NEAR(k.b / static_cast<double>(b), 1.0, relative_tolerance);
    EXPECT_NEAR(k.c / static_cast<double>(c), 1.0, relative_tolerance);
    EXPECT_NEAR(detail::so3_inverse_coefficient(theta_sq) / static_cast<double>(d), 1.0,
                relative_tolerance);
  }
}

// Derivatives by automatic differentiation, through the same code paths Ceres Jets take.
using Ad3 = Eigen::AutoDiffScalar<Eigen::Vector3d>;

Eigen::Vector3<Ad3> seeded(const Eigen::Vector3d& value) {
  Eigen::Vector3<Ad3> x;
  for (int i = 0; i < 3; ++i) x(i) = Ad3(value(i), 3, i);
  return x;
}

Eigen::Matrix3d derivatives(const Eigen::Vector3<Ad3>& y) {
  Eigen::Matrix3d d;
  for (int i = 0; i < 3; ++i) d.row(i) = y(i).derivatives().transpose();
  return d;
}

TEST(So3, AutoDiffOfPerturbationGivesTheRightJacobian) {
  std::vector<Eigen::Vector3d> ws = rotation_vectors(10);
  ws.push_back(Eigen::Vector3d::Zero());
  for (const Eigen::Vector3d& w : ws) {
    const Eigen::Matrix3<Ad3> r_inv = exp_so3(w).transpose().cast<Ad3>();
    const Eigen::Vector3<Ad3> w_plus_d = w.cast<Ad3>() + seeded(Eigen::Vector3d::Zero());
    const Eigen::Vector3<Ad3> y = log_so3(Eigen::Matrix3<Ad3>(r_inv * exp_so3(w_plus_d)));
    EXPECT_LE(max_abs(derivatives(y) - right_jacobian_so3(w)), 1e-12) << w.transpose();
  }
}

TEST(So3, AutoDiffOfLogOfExpIsTheIdentity) {
  std::vector<Eigen::Vector3d> ws = rotation_vectors(11);
  ws.push_back(Eigen::Vector3d::Zero());
  for (const Eigen::Vector3d& w : ws) {
    const Eigen::Vector3<Ad3> y = log_so3(exp_so3(seeded(w)));
    EXPECT_LE((y.unaryExpr([](const Ad3& v) { return v.value(); }) - w).norm(), 1e-13 * w.norm());
    EXPECT_LE(max_abs(derivatives(y) - Eigen::Matrix3d::Identity()), 1e-9) << w.transpose();
  }
}

// The Lie-group functions validate nothing (they run inside solvers); what guards them is
// is_rotation() at an API boundary. It must say no to whatever is not a finite rotation.
TEST(So3, IsRotationRejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  for (const double bad : {kNaN, kInf, -kInf, kHuge}) {
    Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
    m(1, 2) = bad;
    EXPECT_FALSE(is_rotation(m)) << bad;
    EXPECT_FALSE(is_rotation(Eigen::Matrix3d(Eigen::Matrix3d::Identity() * bad))) << bad;
  }
  EXPECT_FALSE(is_rotation(Eigen::MatrixXd(0, 0)));
  EXPECT_FALSE(is_rotation(Eigen::MatrixXd::Identity(4, 4)));
  EXPECT_FALSE(is_rotation(Eigen::Matrix3d::Zero()));
  // Non-finite in, non-finite out, and no crash: the documented contract of the unchecked maths.
  EXPECT_FALSE(exp_so3(Eigen::Vector3d(kNaN, 0, 0)).allFinite());
  EXPECT_FALSE(log_so3(Eigen::Matrix3d::Constant(kNaN)).allFinite());
  EXPECT_TRUE(is_rotation(exp_so3(Eigen::Vector3d(1e100, 0, 0))));  // any angle whose square is finite
  EXPECT_FALSE(exp_so3(Eigen::Vector3d(kHuge, 0, 0)).allFinite());   // |ω|² overflows: NaN, as documented
}

}  // namespace
}  // namespace vbic::geometry
