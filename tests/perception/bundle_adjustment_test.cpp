#include "vbic/perception/bundle_adjustment.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

namespace vbic::perception {
namespace {

StereoCalibration calibration() {
  return {geometry::PinholeIntrinsics::from_horizontal_fov(640, 480, 1.2), 0.05};
}

// Points on a wavy wall 1–1.5 m ahead of five cameras on a short arc; exact stereo observations.
BaProblem make_problem(std::mt19937_64& rng) {
  BaProblem p;
  p.calib = calibration();
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector3d c(0.1 * i - 0.2, 0.02 * i, 0.0);
    p.cameras.push_back({geometry::look_at_camera_pose(c, Eigen::Vector3d(0, 0, 1.3), -Eigen::Vector3d::UnitY()), i == 0});
  }
  for (int j = 0; j < 150; ++j) {
    const double x = u(rng), y = u(rng);
    p.points.push_back({Eigen::Vector3d(x, y, 1.3 + 0.2 * std::sin(4 * x)), false});
  }
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 150; ++j) {
      const Eigen::Vector3d p_C = p.cameras[i].X_WC.inverse() * p.points[j].p_W;
      BaObservation o;
      o.camera = i, o.point = j;
      o.uv = p.calib.intrinsics.project(p_C);
      o.u_right = (j % 3 == 0) ? -1.0 : o.uv.x() - p.calib.bf() / p_C.z();  // a third mono
      p.observations.push_back(o);
    }
  }
  return p;
}

// Half a pixel of noise on every observation, so that the residuals do not vanish.
void add_pixel_noise(BaProblem& problem, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  for (auto& o : problem.observations) {
    o.uv += Eigen::Vector2d(0.5 * n(rng), 0.5 * n(rng));
    if (o.is_stereo()) o.u_right += 0.5 * n(rng);
  }
}

// The analytic Jacobians against Ceres' automatic differentiation of the same residual: the
// same steps from the same start, on noisy observations (so the residuals do not vanish).
TEST(BundleAdjustment, AnalyticJacobiansMatchAutoDiff) {
  std::mt19937_64 rng(11);
  BaProblem start = make_problem(rng);
  add_pixel_noise(start, rng);
  std::normal_distribution<double> n(0.0, 1.0);
  for (std::size_t i = 1; i < start.cameras.size(); ++i) start.cameras[i].X_WC.translation() += Eigen::Vector3d(0.01, -0.005, 0.008);
  for (auto& x : start.points) x.p_W += Eigen::Vector3d(0.005 * n(rng), 0.005 * n(rng), 0.005 * n(rng));
  BaProblem analytic = start, autodiff = start;
  BaOptions options;
  options.max_iterations = 8;
  const BaResult ra = solve_bundle_adjustment(analytic, options);
  options.autodiff = true;
  const BaResult rb = solve_bundle_adjustment(autodiff, options);
  ASSERT_NE(ra.status, BaStatus::failed);
  ASSERT_NE(rb.status, BaStatus::failed);
  EXPECT_NEAR(ra.final_cost, rb.final_cost, 1e-9 * rb.final_cost);
  EXPECT_EQ(ra.iterations, rb.iterations);
  for (std::size_t i = 0; i < start.cameras.size(); ++i) {
    EXPECT_LT((analytic.cameras[i].X_WC.translation() - autodiff.cameras[i].X_WC.translation()).norm(), 1e-9);
    EXPECT_LT(Eigen::AngleAxisd(analytic.cameras[i].X_WC.linear().transpose() * autodiff.cameras[i].X_WC.linear()).angle(),
              1e-9);
  }
  for (std::size_t j = 0; j < start.points.size(); ++j) {
    EXPECT_LT((analytic.points[j].p_W - autodiff.points[j].p_W).norm(), 1e-9);
  }
}

// The two passes in one call (the second reusing the first's problem, outliers switched off in
// place) give what two calls give, bit for bit: with gross outliers, so that the second pass
// runs without some observations (AutoDiff costs, which cannot be switched off, get a new problem).
TEST(BundleAdjustment, TwoPassesInOneProblemMatchTwoSolves) {
  std::mt19937_64 rng(5);
  BaProblem start = make_problem(rng);
  add_pixel_noise(start, rng);
  for (std::size_t k = 0; k < start.observations.size(); k += 37) start.observations[k].uv.x() += 25.0;
  for (auto& o : start.observations) {
    if (o.point == 3) o.uv.y() += o.camera % 2 == 0 ? 30.0 : -30.0;  // every observation of point 3
  }
  for (std::size_t i = 1; i < start.cameras.size(); ++i) start.cameras[i].X_WC.translation() += Eigen::Vector3d(0.01, -0.005, 0.008);
  for (bool autodiff : {false, true}) {
    BaOptions options;
    options.max_iterations = 10;
    options.autodiff = autodiff;
    BaProblem once = start, twice = start;
    const BaResult r_once = solve_bundle_adjustment_two_pass(once, options);
    options.max_iterations = 5;
    const BaResult first = solve_bundle_adjustment(twice, options);
    int disabled = 0;
    for (std::size_t i = 0; i < twice.observations.size(); ++i) {
      twice.observations[i].enabled = first.chi2[i] <= outlier_chi2(twice.observations[i]);
      disabled += twice.observations[i].enabled ? 0 : 1;
    }
    const BaResult r_twice = solve_bundle_adjustment(twice, options);
    EXPECT_GT(disabled, 20);
    ASSERT_NE(r_once.status, BaStatus::failed);
    EXPECT_EQ(r_once.final_cost, r_twice.final_cost);
    EXPECT_EQ(r_once.iterations, r_twice.iterations);
    for (std::size_t i = 0; i < start.cameras.size(); ++i) EXPECT_TRUE(once.cameras[i].X_WC.matrix() == twice.cameras[i].X_WC.matrix());
    for (std::size_t j = 0; j < start.points.size(); ++j) EXPECT_TRUE(once.points[j].p_W == twice.points[j].p_W);
    for (std::size_t i = 0; i < start.observations.size(); ++i) {
      EXPECT_EQ(once.observations[i].enabled, twice.observations[i].enabled);
      EXPECT_EQ(r_once.chi2[i], r_twice.chi2[i]);
    }
  }
}

TEST(BundleAdjustment, RecoversPerturbedCamerasAndPoints) {
  std::mt19937_64 rng(7);
  const BaProblem truth = make_problem(rng);
  BaProblem p = truth;
  std::normal_distribution<double> n(0.0, 1.0);
  for (std::size_t i = 1; i < p.cameras.size(); ++i) {
    const Eigen::Vector3d w(0.01 * n(rng), 0.01 * n(rng), 0.01 * n(rng));
    p.cameras[i].X_WC.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * p.cameras[i].X_WC.linear();
    p.cameras[i].X_WC.translation() += Eigen::Vector3d(0.02 * n(rng), 0.02 * n(rng), 0.02 * n(rng));
  }
  for (auto& x : p.points) x.p_W += Eigen::Vector3d(0.01 * n(rng), 0.01 * n(rng), 0.01 * n(rng));
  BaOptions options;
  options.max_iterations = 50;
  const BaResult r = solve_bundle_adjustment(p, options);
  ASSERT_NE(r.status, BaStatus::failed) << r.message;
  EXPECT_LT(r.final_cost, 1e-12 + 1e-6 * r.initial_cost);
  EXPECT_TRUE(p.cameras[0].X_WC.isApprox(truth.cameras[0].X_WC));  // the gauge did not move
  for (std::size_t i = 0; i < p.cameras.size(); ++i) {
    EXPECT_LT((p.cameras[i].X_WC.translation() - truth.cameras[i].X_WC.translation()).norm(), 1e-6);
  }
  for (std::size_t j = 0; j < p.points.size(); ++j) EXPECT_LT((p.points[j].p_W - truth.points[j].p_W).norm(), 1e-6);
}

TEST(BundleAdjustment, MotionOnlyWithAnOutlier) {
  std::mt19937_64 rng(3);
  BaProblem p = make_problem(rng);
  // Keep camera 2 free, everything else fixed; corrupt one observation grossly.
  for (auto& c : p.cameras) c.fixed = true;
  for (auto& x : p.points) x.fixed = true;
  p.cameras[2].fixed = false;
  const geometry::Posed truth = p.cameras[2].X_WC;
  p.cameras[2].X_WC.translation() += Eigen::Vector3d(0.03, -0.02, 0.01);
  std::size_t bad = 0;
  for (std::size_t k = 0; k < p.observations.size(); ++k) {
    if (p.observations[k].camera == 2) {
      bad = k;
      break;
    }
  }
  p.observations[bad].uv += Eigen::Vector2d(40.0, -30.0);
  const BaResult r = solve_bundle_adjustment(p);
  ASSERT_NE(r.status, BaStatus::failed) << r.message;
  EXPECT_LT((p.cameras[2].X_WC.translation() - truth.translation()).norm(), 2e-3);  // Huber: the outlier barely pulls
  EXPECT_GT(r.chi2[bad], outlier_chi2(p.observations[bad]));
  EXPECT_DOUBLE_EQ(observation_chi2(p.calib, p.cameras[2].X_WC, p.points[0].p_W, p.observations[bad]), r.chi2[bad]);
}

TEST(BundleAdjustment, RejectsAProblemWithoutGaugeOrWithBadIndices) {
  std::mt19937_64 rng(1);
  BaProblem p = make_problem(rng);
  p.cameras[0].fixed = false;
  EXPECT_THROW((void)solve_bundle_adjustment(p), std::invalid_argument);
  p = make_problem(rng);
  p.observations[5].point = 1000;
  EXPECT_THROW((void)solve_bundle_adjustment(p), std::invalid_argument);
  p = make_problem(rng);
  p.observations[5].sigma_px = 0.0;
  EXPECT_THROW((void)solve_bundle_adjustment(p), std::invalid_argument);
}

TEST(BundleAdjustment, PointBehindCameraHasInfiniteChi2) {
  const StereoCalibration c = calibration();
  BaObservation o;
  EXPECT_TRUE(std::isinf(observation_chi2(c, geometry::Posed::Identity(), Eigen::Vector3d(0, 0, -1), o)));
}

TEST(BundleAdjustment, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  std::mt19937_64 rng(7);
  const BaProblem good = make_problem(rng);
  const auto solve_with = [&](auto change, BaOptions options = {}) {
    return [=] {
      BaProblem p = good;
      change(p);
      (void)solve_bundle_adjustment(p, options);
    };
  };
  const auto same = [](BaProblem&) {};
  const auto options_with = [](auto change) {
    BaOptions o;
    change(o);
    return o;
  };
  vbic::testing::expect_all_rejected({
      {"camera NaN", solve_with([&](auto& p) { p.cameras[2].X_WC.translation().x() = kNaN; }), "camera 2"},
      {"camera inf rotation", solve_with([&](auto& p) { p.cameras[3].X_WC.linear()(0, 0) = kInf; }), "camera 3"},
      {"point NaN", solve_with([&](auto& p) { p.points[40].p_W.z() = kNaN; }), "point 40"},
      {"uv NaN", solve_with([&](auto& p) { p.observations[9].uv.x() = kNaN; }), "observation 9"},
      {"u_right inf", solve_with([&](auto& p) { p.observations[10].u_right = kInf; }), "observation 10"},
      {"sigma NaN", solve_with([&](auto& p) { p.observations[11].sigma_px = kNaN; }), "observation 11"},
      {"sigma inf", solve_with([&](auto& p) { p.observations[12].sigma_px = kInf; }), "observation 12"},
      {"sigma 0", solve_with([](auto& p) { p.observations[13].sigma_px = 0; }), "observation 13"},
      {"camera index -1", solve_with([](auto& p) { p.observations[0].camera = -1; }), "observation 0"},
      {"point index 2^31-1", solve_with([](auto& p) { p.observations[1].point = 2147483647; }), "observation 1"},
      {"no fixed camera", solve_with([](auto& p) { p.cameras[0].fixed = false; }), "gauge"},
      {"intrinsics fx 0", solve_with([](auto& p) { p.calib.intrinsics.fx = 0; }), "fx"},
      {"iterations -1", solve_with(same, options_with([](auto& o) { o.max_iterations = -1; })), "max_iterations"},
      {"huber NaN", solve_with(same, options_with([&](auto& o) { o.huber_stereo = kNaN; })), "huber_stereo"},
      {"huber 0", solve_with(same, options_with([](auto& o) { o.huber_mono = 0; })), "huber_mono"},
      {"dense schur -1", solve_with(same, options_with([](auto& o) { o.max_dense_schur_cameras = -1; })), "max_dense_schur_cameras"},
      {"threads 0", solve_with(same, options_with([](auto& o) { o.num_threads = 0; })), "num_threads"},
      {"threads 2^31-1", solve_with(same, options_with([](auto& o) { o.num_threads = 2147483647; })), "num_threads"},
  });
  // An empty problem has nothing to optimise; a disabled observation's data is not used but checked.
  BaProblem empty;
  empty.calib = good.calib;
  EXPECT_EQ(solve_bundle_adjustment(empty).status, BaStatus::converged);
}

}  // namespace
}  // namespace vbic::perception
