// Speed of the feature mapping per 640 × 480 stereo frame, by stage: ORB extraction of one image,
// the stereo front end (left and right extraction in one or two threads), and a whole 40-frame
// scan of the half-cylinder (the perception tests' sequence, rendered once in-process) mapped
// frame by frame with the local BA inside track() (delay 0) or in the background (delay 1, 2).
// The scan's counters are per frame, in ms: front_end, tracking (search by projection, motion-only
// BA, keyframe decision), insertion (keyframe insertion, with the local BA when delay = 0),
// ba_wait (blocked on the background BA), path (all of the above: the tracking thread's time,
// mean and max) and bg_ba (the background BA's solve time, in its own thread).
// BM_LocalBundleAdjustment solves a problem the size of a local BA on a 160-frame scan (8 free
// and 24 fixed cameras, 2500 points, ~24 000 observations, 70 % with depth; synthetic, seeded)
// in one pass or in the local BA's two; its CPU column is the less load-dependent figure. Run from anywhere:
// the scene is found in the source tree. The machine's load changes the numbers (2 shared cores);
// results: docs/benchmarks.md "Feature mapping".
#include "perception/scan_fixture.hpp"
#include "vbic/perception/feature_mapper.hpp"
#include "vbic/perception/front_end.hpp"

#include "vbic/perception/bundle_adjustment.hpp"

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <vector>

namespace {

using namespace vbic;
using Clock = std::chrono::steady_clock;

struct Scan {
  perception::StereoCalibration calib;
  std::vector<render::StereoFrame> frames;
};

const Scan& scan() {
  static const Scan s = [] {
    std::filesystem::current_path(VBIC_SOURCE_DIR);
    perception::testing::SceneData scene = perception::testing::load_scene("half_cylinder");
    render::CameraRigParams rig_params;
    rig_params.baseline_m = 0.05;
    render::CameraRig rig(*scene.renderer, rig_params);
    Scan out;
    out.calib = {rig_params.intrinsics, rig_params.baseline_m};
    for (const geometry::Posed& X_WC :
         perception::testing::arc_poses({1.5, 0.0, 1.5}, {-1.0, 0.0, 0.0}, 1.0, 50.0, 40)) {
      out.frames.push_back(rig.render_stereo(X_WC));
    }
    return out;
  }();
  return s;
}

double ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

void BM_OrbExtraction(benchmark::State& state) {
  const Scan& s = scan();
  for (auto _ : state) benchmark::DoNotOptimize(perception::extract_orb(s.frames[0].left));
}
BENCHMARK(BM_OrbExtraction)->Unit(benchmark::kMillisecond);

void BM_StereoFrontEnd(benchmark::State& state) {
  const Scan& s = scan();
  perception::FrontEndParams params;
  params.parallel_stereo_extraction = state.range(0) != 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(perception::make_stereo_frame(s.frames[0].left, s.frames[0].right, s.calib, params));
  }
}
BENCHMARK(BM_StereoFrontEnd)->ArgName("parallel")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_MapScan(benchmark::State& state) {
  const Scan& s = scan();
  perception::MapperParams mp;
  mp.local_ba_delay_frames = static_cast<int>(state.range(0));
  perception::FrontEndParams fp;
  fp.parallel_stereo_extraction = state.range(1) != 0;
  double front = 0, tracking = 0, insertion = 0, wait = 0, bg = 0, path = 0, path_max = 0;
  int frames = 0;
  for (auto _ : state) {
    perception::FeatureMapper mapper(s.calib, mp);
    for (std::size_t i = 0; i < s.frames.size(); ++i) {
      const auto t0 = Clock::now();
      const perception::Frame f =
          perception::make_stereo_frame(s.frames[i].left, s.frames[i].right, s.calib, fp, 0.1 * static_cast<double>(i));
      const auto t1 = Clock::now();
      const perception::TrackResult r = mapper.track(f);
      const auto t2 = Clock::now();
      front += ms(t0, t1);
      tracking += r.tracking_ms;
      insertion += r.mapping_ms;
      wait += r.ba_wait_ms;
      bg += r.background_ba_ms;
      path += ms(t0, t2);
      path_max = std::max(path_max, ms(t0, t2));
      ++frames;
    }
    benchmark::DoNotOptimize(mapper.finish());
  }
  const auto per_frame = [&](double v) { return benchmark::Counter(v / frames); };
  state.counters["front_end"] = per_frame(front);
  state.counters["tracking"] = per_frame(tracking);
  state.counters["insertion"] = per_frame(insertion);
  state.counters["ba_wait"] = per_frame(wait);
  state.counters["path"] = per_frame(path);
  state.counters["path_max"] = path_max;
  state.counters["bg_ba"] = per_frame(bg);
}
BENCHMARK(BM_MapScan)
    ->ArgNames({"delay", "parallel"})
    ->Args({0, 0})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Args({4, 1})
    ->Iterations(2)
    ->Unit(benchmark::kMillisecond);

// Cameras on a 60° arc at 1 m around points on a half-cylinder of radius 0.3 m, each point
// observed by every camera that sees it within ±25° of the image centre.
perception::BaProblem local_ba_problem() {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  perception::BaProblem problem;
  problem.calib = {geometry::PinholeIntrinsics::from_horizontal_fov(640, 480, 1.15), 0.05};
  const int cameras = 32;
  for (int c = 0; c < cameras; ++c) {
    const double a = (c / (cameras - 1.0) - 0.5) * std::numbers::pi / 3.0;
    const Eigen::Vector3d p_WC(-std::cos(a), std::sin(a), 0.05 * std::sin(3.0 * a));
    geometry::Posed X_WC = geometry::look_at_camera_pose(p_WC, Eigen::Vector3d::Zero());
    const bool fixed = c < cameras - 8;
    if (!fixed) X_WC.translation() += Eigen::Vector3d(0.001, -0.001, 0.0005);
    problem.cameras.push_back({X_WC, fixed});
  }
  std::vector<Eigen::Vector3d> truth;
  while (truth.size() < 2500) {
    const double a = (unit(rng) - 0.5) * std::numbers::pi / 2.0, z = (unit(rng) - 0.5) * 0.5;
    truth.emplace_back(-0.3 * std::cos(a) + 0.3, 0.3 * std::sin(a), z);
  }
  for (std::size_t i = 0; i < truth.size(); ++i) {
    problem.points.push_back({truth[i] + Eigen::Vector3d(0.002, -0.001, 0.001), false});
    for (int c = 0; c < cameras; ++c) {
      const geometry::Posed X_CW = geometry::inverse(problem.cameras[static_cast<std::size_t>(c)].X_WC);
      const Eigen::Vector3d p_C = X_CW * truth[i];
      if (p_C.z() <= 0.0 || std::abs(p_C.x() / p_C.z()) > 0.47 || std::abs(p_C.y() / p_C.z()) > 0.47) continue;
      if (unit(rng) > 0.3) continue;  // not every keyframe finds every point
      perception::BaObservation o;
      o.camera = c;
      o.point = static_cast<int>(i);
      o.uv = problem.calib.intrinsics.project(p_C) + Eigen::Vector2d(noise(rng), noise(rng));
      if (unit(rng) < 0.7) o.u_right = o.uv.x() - problem.calib.bf() / p_C.z() + noise(rng);
      problem.observations.push_back(o);
    }
  }
  return problem;
}

// two_pass 0: one solve of 5 iterations; 1: the local BA's two passes of 5 (outliers out in
// between) as two solves; 2: the same in one call (the second pass reuses the problem).
void BM_LocalBundleAdjustment(benchmark::State& state) {
  const perception::BaProblem start = local_ba_problem();
  perception::BaOptions options;
  options.max_iterations = 5;
  for (auto _ : state) {
    perception::BaProblem problem = start;
    if (state.range(0) == 2) {
      options.max_iterations = 10;
      benchmark::DoNotOptimize(perception::solve_bundle_adjustment_two_pass(problem, options));
      continue;
    }
    const perception::BaResult first = perception::solve_bundle_adjustment(problem, options);
    if (state.range(0) == 1) {
      for (std::size_t i = 0; i < problem.observations.size(); ++i) {
        problem.observations[i].enabled = first.chi2[i] <= perception::outlier_chi2(problem.observations[i]);
      }
      benchmark::DoNotOptimize(perception::solve_bundle_adjustment(problem, options));
    }
  }
  state.counters["observations"] = static_cast<double>(start.observations.size());
}
BENCHMARK(BM_LocalBundleAdjustment)->ArgName("two_pass")->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
