// The local surface fits behind the default projection (an internal component: src/planning):
// the clean single-sheet fit and the verdict of its residual test, and the mixture's two sheets.
#include "../../src/planning/layered_surface_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace vbic::planning::detail {
namespace {

// Points of a ball of radius r in the local frame: a sheet z = a x + b y + c x² (σ noise),
// optionally a second sheet `gap` below it, and a cluster `lift` in front.
struct SheetScene {
  double radius = 0.03, sigma = 0.002, gap = 0, lift = 0;
  int points = 600, cluster_points = 0;
};
std::vector<Eigen::Vector3d> sample(const SheetScene& s, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> g(0, 1);
  std::vector<Eigen::Vector3d> out;
  const auto height = [](double x, double y) { return 0.1 * x - 0.05 * y + 1.5 * x * x; };
  while (static_cast<int>(out.size()) < s.points) {
    const double x = s.radius * u(rng), y = s.radius * u(rng);
    if (x * x + y * y > s.radius * s.radius) continue;
    const double below = (s.gap > 0 && out.size() % 2 == 1) ? s.gap : 0.0;
    out.emplace_back(x, y, height(x, y) - below + s.sigma * g(rng));
  }
  for (int k = 0; k < s.cluster_points; ++k) {
    out.emplace_back(0.005 * g(rng), 0.005 * g(rng), s.lift + 0.005 * g(rng));
  }
  return out;
}

TEST(SingleSheetFit, RecoversACleanCurvedSheet) {
  const SheetScene scene;
  int one_sheet = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const SingleSheetFit fit = fit_single_sheet(sample(scene, seed), scene.radius, scene.sigma);
    if (fit.verdict != SheetVerdict::one_sheet) continue;
    ++one_sheet;
    EXPECT_NEAR(fit.layer.height(0, 0, scene.radius), 0.0, 0.5e-3);
    const Eigen::Vector2d g = fit.layer.gradient(0, 0, scene.radius);
    EXPECT_NEAR(g.x(), 0.1, 0.02);
    EXPECT_NEAR(g.y(), -0.05, 0.02);
    EXPECT_NEAR(fit.layer.sigma, scene.sigma, 0.3 * scene.sigma);
  }
  EXPECT_GE(one_sheet, 36);  // a clean sheet rarely needs the mixture
}

TEST(SingleSheetFit, SendsTwoCloseSheetsToTheMixture) {
  SheetScene scene;
  scene.gap = 0.005;  // a thin plate, 2.5σ
  int one_sheet = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    // The cloud's noise estimate is inflated by the second sheet, as it is on a thin plate.
    const SingleSheetFit fit = fit_single_sheet(sample(scene, seed), scene.radius, 1.55 * scene.sigma);
    one_sheet += fit.verdict == SheetVerdict::one_sheet;
  }
  EXPECT_LE(one_sheet, 1);
}

// A cluster of outliers in front of the sheet (150 points against 600, 5 mm wide, right at the
// crossing) stays mostly out of the band: the fit either shrugs it off or leaves the ray to the
// mixture. Even one sitting on the sheet moves it by less than half the noise.
TEST(SingleSheetFit, KeepsClustersInFrontOutOfTheFit) {
  SheetScene scene;
  scene.cluster_points = 150;
  for (const double lift : {0.015, 0.003}) {
    scene.lift = lift;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      const SingleSheetFit fit = fit_single_sheet(sample(scene, seed), scene.radius, scene.sigma);
      if (fit.verdict != SheetVerdict::one_sheet) continue;
      SCOPED_TRACE(lift);
      EXPECT_NEAR(fit.layer.height(0, 0, scene.radius), 0.0, lift > 0.01 ? 0.6e-3 : 1.0e-3);
      EXPECT_NEAR(fit.layer.gradient(0, 0, scene.radius).x(), 0.1, 0.03);
    }
  }
}

TEST(SingleSheetFit, SendsANoisierSheetThanTheCloudsToTheMixture) {
  SheetScene scene;
  scene.sigma = 0.004;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    EXPECT_NE(fit_single_sheet(sample(scene, seed), scene.radius, 0.002).verdict, SheetVerdict::one_sheet);
  }
}


// Two sheets 2.5σ apart (a thin plate's faces) with the cloud's noise known: the mixture splits
// them, and its front sheet is the near face, not the merged middle 2.5 mm behind it.
TEST(LayeredFit, SplitsTwoSheetsTwoAndAHalfNoiseLevelsApart) {
  SheetScene scene;
  scene.gap = 0.005;
  scene.points = 800;
  LayeredFitOptions options;
  options.prior_sigma = scene.sigma;
  int split = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const LayeredFit fit = fit_layers(sample(scene, seed), scene.radius, options);
    ASSERT_TRUE(fit.valid);
    if (fit.layers.size() != 2) continue;
    ++split;
    SCOPED_TRACE(seed);
    EXPECT_NEAR(fit.layers[0].height(0, 0, scene.radius), 0.0, 0.6e-3);
    EXPECT_NEAR(fit.layers[1].height(0, 0, scene.radius), -scene.gap, 0.6e-3);
    EXPECT_NEAR(fit.layers[0].gradient(0, 0, scene.radius).x(), 0.1, 0.03);
  }
  EXPECT_GE(split, 19);
}

// One sheet with the cloud's noise is never split, whatever its shape.
TEST(LayeredFit, KeepsOneSheetWithTheCloudsNoiseWhole) {
  SheetScene scene;
  scene.points = 800;
  LayeredFitOptions options;
  options.prior_sigma = scene.sigma;
  int split = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const LayeredFit fit = fit_layers(sample(scene, seed), scene.radius, options);
    ASSERT_TRUE(fit.valid);
    split += fit.layers.size() == 2;
  }
  EXPECT_LE(split, 1);
}

}  // namespace
}  // namespace vbic::planning::detail
