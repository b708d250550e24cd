// The normal from local jets (an internal component: src/planning/local_jet.hpp), against
// analytic surfaces: the error of the normal, and whether the uncertainty it reports is that
// error's size.
#include "../../src/planning/local_jet.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <stdexcept>

namespace vbic::planning::detail {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A height field z = h(x, y) of the world, sampled uniformly by area around a footpoint, with
// isotropic noise, expressed in the local frame there (origin on the surface, z its normal).
struct HeightField {
  std::function<double(double, double)> h;
  std::function<Eigen::Vector2d(double, double)> grad;
};

struct Patch {
  std::vector<Eigen::Vector3d> points_L;
  Eigen::Matrix3d R_WL;  // columns: the local axes in the world
};

Patch sample(const HeightField& f, const Eigen::Vector2d& foot, double half_width, double density, double sigma,
             double max_slope, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-half_width, half_width), accept(0.0, std::sqrt(1 + max_slope * max_slope));
  std::normal_distribution<double> g(0.0, sigma);
  const Eigen::Vector2d g0 = f.grad(foot.x(), foot.y());
  const Eigen::Vector3d n = Eigen::Vector3d(-g0.x(), -g0.y(), 1.0).normalized();
  const Eigen::Vector3d x = n.unitOrthogonal();
  Patch p;
  p.R_WL.col(0) = x;
  p.R_WL.col(1) = n.cross(x);
  p.R_WL.col(2) = n;
  const Eigen::Vector3d origin(foot.x(), foot.y(), f.h(foot.x(), foot.y()));
  const auto count = static_cast<int>(density * 4 * half_width * half_width);
  for (int k = 0; k < count; ++k) {
    const double a = foot.x() + u(rng), b = foot.y() + u(rng);
    const Eigen::Vector2d slope = f.grad(a, b);
    if (!slope.allFinite() || slope.norm() > max_slope + 1e-9) continue;  // beyond the patch
    if (accept(rng) > Eigen::Vector3d(slope.x(), slope.y(), 1.0).norm()) continue;
    const Eigen::Vector3d p_W = Eigen::Vector3d(a, b, f.h(a, b)) + Eigen::Vector3d(g(rng), g(rng), g(rng));
    p.points_L.push_back(p.R_WL.transpose() * (p_W - origin));
  }
  return p;
}

JetNormalOptions options(double sigma) {
  JetNormalOptions o;
  o.start_radius = 0.012;
  o.max_radius = 0.04;
  o.noise_sigma = sigma;
  return o;
}

// Over many patches: the mean angle between the jet's normal and the true one, and the RMS
// of that error per tangent axis over the RMS of the reported uncertainty.
struct Score {
  double mean_error_deg = 0;
  double calibration = 0;  // measured / reported, per axis
  int cubic = 0;
  int trials = 0;
};
Score score(const HeightField& f, const std::vector<Eigen::Vector2d>& feet, double sigma, double max_slope) {
  Score s;
  double err2 = 0, sigma2 = 0;
  std::uint64_t seed = 1;
  for (const auto& foot : feet) {
    for (int trial = 0; trial < 6; ++trial) {
      const Patch p = sample(f, foot, 0.045, 6e5, sigma, max_slope, seed++);
      const JetNormal jet = estimate_jet_normal(p.points_L, {}, options(sigma));
      EXPECT_TRUE(jet.valid);
      if (!jet.valid) continue;
      // The true normal is the local z: the error is the angle of the jet's normal from it.
      const double angle = std::acos(std::clamp(jet.normal().z(), -1.0, 1.0));
      s.mean_error_deg += angle / kDeg;
      err2 += 0.5 * angle * angle;
      sigma2 += jet.sigma_rad() * jet.sigma_rad();
      s.cubic += jet.order == 3;
      ++s.trials;
    }
  }
  s.mean_error_deg /= s.trials;
  s.calibration = std::sqrt(err2 / sigma2);
  return s;
}

TEST(JetNormal, PlaneTakesTheWidestQuadric) {
  const HeightField plane{[](double x, double y) { return 0.2 * x - 0.1 * y; },
                          [](double, double) { return Eigen::Vector2d(0.2, -0.1); }};
  const Score s = score(plane, {{0, 0}, {0.1, 0.05}}, 0.002, 0.3);
  // 2σ / (r √n) over ≈ 2900 points of a 4 cm disc: 0.11° per axis, 0.13° mean; a disc stopped
  // short by chance now and then costs some of that.
  EXPECT_LT(s.mean_error_deg, 0.3);
  EXPECT_LE(s.cubic, 1);  // no cubic terms to find
  EXPECT_GT(s.calibration, 1 / 1.5);
  EXPECT_LT(s.calibration, 1.5);
}

TEST(JetNormal, SphereAndCylinderHaveNoCubicBias) {
  // Constant curvature has no cubic terms at any point: the quadric stays unbiased.
  const double R = 0.1;
  const HeightField sphere{[R](double x, double y) { return std::sqrt(R * R - x * x - y * y); },
                           [R](double x, double y) {
                             const double z = std::sqrt(R * R - x * x - y * y);
                             return Eigen::Vector2d(-x / z, -y / z);
                           }};
  const Score on_sphere = score(sphere, {{0, 0}, {0.02, 0.01}}, 0.001, 1.0);
  EXPECT_LT(on_sphere.mean_error_deg, 0.3);
  EXPECT_GT(on_sphere.calibration, 1 / 1.5);
  EXPECT_LT(on_sphere.calibration, 1.5);
  const double Rc = 0.08;
  const HeightField cylinder{[Rc](double x, double) { return std::sqrt(Rc * Rc - x * x); },
                             [Rc](double x, double) { return Eigen::Vector2d(-x / std::sqrt(Rc * Rc - x * x), 0.0); }};
  const Score on_cylinder = score(cylinder, {{0, 0}, {0.01, 0}}, 0.001, 1.0);
  EXPECT_LT(on_cylinder.mean_error_deg, 0.3);
  EXPECT_GT(on_cylinder.calibration, 1 / 1.5);
  EXPECT_LT(on_cylinder.calibration, 1.5);
}

TEST(JetNormal, SharpRidgesNeedTheCubicAndReportItsError) {
  // Cosine ridges of crest radius 3 cm, the normal swinging ±40° (as the accuracy sweep's):
  // on the flanks the curvature changes fastest, a quadric over a useful disc is degrees off.
  const double R = 0.03, slope = std::tan(40 * kDeg);
  const double k = 1.0 / (R * slope), a = slope * slope * R;
  const HeightField ridges{[=](double x, double) { return a * std::cos(k * x); },
                           [=](double x, double) { return Eigen::Vector2d(-a * k * std::sin(k * x), 0.0); }};
  const double quarter = std::numbers::pi / (2 * k);
  const Score s = score(ridges, {{0, 0}, {0.5 * quarter, 0}, {quarter, 0}, {1.5 * quarter, 0.02}}, 0.002, slope);
  EXPECT_LT(s.mean_error_deg, 1.0);  // the floor is 1.5°
  EXPECT_GE(s.cubic, s.trials / 3);
  EXPECT_GT(s.calibration, 1 / 1.5);
  EXPECT_LT(s.calibration, 1.5);
}

TEST(JetNormal, APlaneMappedWithCorrelatedError) {
  // A mapped cloud's error is not independent from point to point (a stereo pair's depth
  // errors come in patches): a flat sheet whose points share a smooth error field of 1 mm RMS
  // (random waves of 0.5 to 1.5 cm) besides their own 1.5 mm. Least squares counts every point
  // as independent: Lepski's test then finds the larger discs "disagreeing" and stops at a
  // small one, and the cubic terms come out "significant"; they are the error's. The quadric
  // over the widest disc averages the field out best (without the correlation taken into
  // account: 1.26° mean, 2 cubics of 30).
  const HeightField plane{[](double, double) { return 0.0; }, [](double, double) { return Eigen::Vector2d::Zero(); }};
  double mean_error = 0;
  int cubic = 0, trials = 0;
  for (std::uint64_t seed = 11; seed < 41; ++seed) {
    Patch p = sample(plane, {0, 0}, 0.045, 6e5, 0.0015, 0.0, seed);
    std::mt19937_64 rng(seed + 1000);
    std::uniform_real_distribution<double> angle(0.0, 2 * std::numbers::pi), wavelength(0.005, 0.015);
    std::vector<Eigen::Vector3d> waves;  // direction × wavenumber, phase
    for (int k = 0; k < 8; ++k) {
      const double a = angle(rng), kk = 2 * std::numbers::pi / wavelength(rng);
      waves.emplace_back(kk * std::cos(a), kk * std::sin(a), angle(rng));
    }
    const double amplitude = 0.001 / std::sqrt(4.0);  // 8 waves of RMS A/√2: 1 mm RMS in all
    for (auto& q : p.points_L) {
      for (const auto& w : waves) q.z() += amplitude * std::cos(w.x() * q.x() + w.y() * q.y() + w.z());
    }
    // The scatter the sheet was established with counts both errors, as a fit on the map's
    // points measures it.
    const JetNormal jet = estimate_jet_normal(p.points_L, {}, options(std::hypot(0.0015, 0.001)));
    ASSERT_TRUE(jet.valid);
    mean_error += std::acos(std::clamp(jet.normal().z(), -1.0, 1.0)) / kDeg;
    cubic += jet.order == 3;
    ++trials;
  }
  mean_error /= trials;
  EXPECT_LE(cubic, trials / 10);
  EXPECT_LT(mean_error, 1.0);
}

TEST(JetNormal, LeavesOutAClusterInFrontAndASheetBehind) {
  const HeightField plane{[](double, double) { return 0.0; }, [](double, double) { return Eigen::Vector2d::Zero(); }};
  Patch p = sample(plane, {0, 0}, 0.045, 6e5, 0.0005, 0.0, 3);
  std::vector<char> on_sheet(p.points_L.size(), 1);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 0.003);
  for (int k = 0; k < 300; ++k) {  // a cluster 2 cm in front, off to one side
    p.points_L.emplace_back(0.02 + g(rng), g(rng), 0.02 + g(rng));
    on_sheet.push_back(0);
  }
  const Patch behind = sample(plane, {0, 0}, 0.045, 6e5, 0.0005, 0.0, 4);
  for (const auto& q : behind.points_L) {  // a tilted sheet 8 mm behind
    p.points_L.emplace_back(q.x(), q.y(), q.z() - 0.008 + 0.05 * q.x());
    on_sheet.push_back(0);
  }
  const JetNormal jet = estimate_jet_normal(p.points_L, on_sheet, options(0.0005));
  ASSERT_TRUE(jet.valid);
  EXPECT_LT(std::acos(jet.normal().z()) / kDeg, 0.1);
}

TEST(JetNormal, RejectsBadOptions) {
  const std::vector<Eigen::Vector3d> none;
  JetNormalOptions o = options(0.001);
  o.start_radius = 0;
  EXPECT_THROW((void)estimate_jet_normal(none, {}, o), std::invalid_argument);
  o = options(0.001);
  o.max_radius = 0.5 * o.start_radius;
  EXPECT_THROW((void)estimate_jet_normal(none, {}, o), std::invalid_argument);
  o = options(0.001);
  o.growth = 1.0;
  EXPECT_THROW((void)estimate_jet_normal(none, {}, o), std::invalid_argument);
  o = options(std::nan(""));
  EXPECT_THROW((void)estimate_jet_normal(none, {}, o), std::invalid_argument);
  const std::vector<Eigen::Vector3d> two(2, Eigen::Vector3d::Zero());
  EXPECT_THROW((void)estimate_jet_normal(two, {1}, options(0.001)), std::invalid_argument);
  EXPECT_FALSE(estimate_jet_normal(two, {}, options(0.001)).valid);  // too few points
}

}  // namespace
}  // namespace vbic::planning::detail
