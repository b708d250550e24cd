#include "vbic/planning/footpoint_smoothing.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cmath>
#include <numbers>
#include <random>

namespace vbic::planning {
namespace {

// Rays along +x from the plane x = 0, at y = s (a straight open path), onto a surface x = h(y).
struct Path {
  std::vector<Eigen::Vector3d> starts;
  std::vector<Footpoint> exact;
};

template <typename Depth, typename Normal>
Path make_path(int n, double length, Depth depth, Normal normal) {
  Path p;
  for (int k = 0; k < n; ++k) {
    const double y = -0.5 * length + length * k / (n - 1);
    p.starts.emplace_back(0.0, y, 1.0);
    Footpoint f;
    f.status = FootpointStatus::ok;
    f.p_WF = Eigen::Vector3d(depth(y), y, 1.0);
    f.n_WF = normal(y);
    f.ray_parameter = depth(y);
    p.exact.push_back(f);
  }
  return p;
}

TEST(FootpointSmoothing, LeavesATiltedPlaneExactlyWhereItIs) {
  // A plane tilted 40° to the curve plane: a linear depth trend, which a moving average would
  // pull in at the ends and a local linear fit keeps.
  const double slope = std::tan(40.0 * std::numbers::pi / 180.0);
  const Eigen::Vector3d n = Eigen::Vector3d(-1.0, slope, 0.0).normalized();
  const Path p = make_path(60, 0.3, [&](double y) { return 1.0 + slope * y; }, [&](double) { return n; });
  const auto out = smooth_along_path(p.starts, Eigen::Vector3d::UnitX(), p.exact, 0.01, false);
  for (std::size_t k = 0; k < out.size(); ++k) {
    EXPECT_LT((out[k].p_WF - p.exact[k].p_WF).norm(), 1e-9) << k;
    EXPECT_LT((out[k].n_WF - n).norm(), 1e-9) << k;
  }
}

TEST(FootpointSmoothing, ReducesNoiseAndKeepsTheBiasOnACylinderBelowKappaSigmaSquared) {
  const double r = 0.3, sigma = 0.01;
  auto depth = [&](double y) { return 1.3 - std::sqrt(r * r - y * y); };
  auto normal = [&](double y) { return Eigen::Vector3d(-std::sqrt(r * r - y * y), y, 0.0).normalized(); };
  Path p = make_path(100, 0.3, depth, normal);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<Footpoint> noisy = p.exact;
  for (Footpoint& f : noisy) {
    f.p_WF.x() += 0.001 * noise(rng);  // 1 mm along the ray
    f.n_WF = (f.n_WF + 0.05 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng))).normalized();  // ≈ 3°
  }
  const auto exact_out = smooth_along_path(p.starts, Eigen::Vector3d::UnitX(), p.exact, sigma, false);
  const auto noisy_out = smooth_along_path(p.starts, Eigen::Vector3d::UnitX(), noisy, sigma, false);
  double bias = 0, before = 0, after = 0, angle_before = 0, angle_after = 0;
  for (std::size_t k = 0; k < p.exact.size(); ++k) {
    bias = std::max(bias, (exact_out[k].p_WF - p.exact[k].p_WF).norm());
    EXPECT_NEAR(exact_out[k].p_WF.y(), p.exact[k].p_WF.y(), 1e-12) << "stays on its ray";
    before += (noisy[k].p_WF - p.exact[k].p_WF).squaredNorm();
    after += (noisy_out[k].p_WF - p.exact[k].p_WF).squaredNorm();
    angle_before += std::acos(std::min(1.0, noisy[k].n_WF.dot(p.exact[k].n_WF)));
    angle_after += std::acos(std::min(1.0, noisy_out[k].n_WF.dot(p.exact[k].n_WF)));
  }
  EXPECT_LT(bias, sigma * sigma / r);
  EXPECT_LT(after, before / 4);         // depth noise RMS halved at least
  EXPECT_LT(angle_after, angle_before / 2);
}

TEST(FootpointSmoothing, WrapsAClosedPathAndSkipsFailedSamples) {
  // A circle of rays onto a plane: every footpoint is exact, one is missing.
  std::vector<Eigen::Vector3d> starts;
  std::vector<Footpoint> f;
  for (int k = 0; k < 40; ++k) {
    const double a = 2 * std::numbers::pi * k / 40;
    starts.emplace_back(0.0, 0.1 * std::cos(a), 0.1 * std::sin(a));
    Footpoint fp;
    fp.status = k == 7 ? FootpointStatus::hole : FootpointStatus::ok;
    if (fp.ok()) {
      fp.p_WF = starts.back() + Eigen::Vector3d(0.5, 0, 0);
      fp.n_WF = -Eigen::Vector3d::UnitX();
    }
    f.push_back(fp);
  }
  const auto out = smooth_along_path(starts, Eigen::Vector3d::UnitX(), f, 0.02, true);
  EXPECT_EQ(out[7].status, FootpointStatus::hole);
  EXPECT_TRUE(out[7].p_WF.hasNaN());
  for (std::size_t k = 0; k < out.size(); ++k) {
    if (k != 7) {
      EXPECT_LT((out[k].p_WF - f[k].p_WF).norm(), 1e-9) << k;
    }
  }
  EXPECT_THROW((void)smooth_along_path(starts, Eigen::Vector3d::UnitX(), f, -1.0, true), std::invalid_argument);
  EXPECT_THROW((void)smooth_along_path({}, Eigen::Vector3d::UnitX(), f, 0.01, true), std::invalid_argument);
}

TEST(FootpointSmoothing, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const Path path = make_path(8, 0.2, [](double) { return 0.5; }, [](double) { return Eigen::Vector3d(-1, 0, 0); });
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  const auto smooth = [&](auto change, Eigen::Vector3d direction, double sigma) {
    return [=] {
      Path p = path;
      change(p);
      (void)smooth_along_path(p.starts, direction, p.exact, sigma, false);
    };
  };
  const auto same = [](Path&) {};
  vbic::testing::expect_all_rejected({
      {"sizes differ", smooth([](auto& p) { p.starts.pop_back(); }, x, 0.01), "starts for"},
      {"sigma NaN", smooth(same, x, kNaN), "sigma_m"},
      {"sigma inf", smooth(same, x, kInf), "sigma_m"},
      {"sigma -1", smooth(same, x, -1.0), "sigma_m"},
      {"direction zero", smooth(same, Eigen::Vector3d::Zero(), 0.01), "direction"},
      {"direction NaN", smooth(same, Eigen::Vector3d(kNaN, 0, 0), 0.01), "direction"},
      {"direction 1e300 (its norm overflows)", smooth(same, Eigen::Vector3d(kHuge, 0, 0), 0.01), "direction"},
      {"start NaN", smooth([&](auto& p) { p.starts[5].x() = kNaN; }, x, 0.01), "start 5"},
      {"ok footpoint inf", smooth([&](auto& p) { p.exact[6].n_WF.y() = kInf; }, x, 0.01), "6"},
  });
  EXPECT_TRUE(smooth_along_path({}, x, {}, 0.01, true).empty());
  // A huge σ is a plain least-squares line over the whole path: still finite.
  for (const Footpoint& f : smooth_along_path(path.starts, x, path.exact, kHuge, false)) EXPECT_TRUE(f.p_WF.allFinite());
}

}  // namespace
}  // namespace vbic::planning
