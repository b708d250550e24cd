// Speed of the feature mapping per 640 × 480 stereo frame, by stage: ORB extraction of one image,
// the stereo front end (left and right extraction in one or two threads), and a whole 40-frame
// scan of the half-cylinder (the perception tests' sequence, rendered once in-process) mapped
// frame by frame with the local BA inside track() (delay 0) or in the background (delay 1, 2).
// The scan's counters are per frame, in ms: front_end, tracking (search by projection, motion-only
// BA, keyframe decision), insertion (keyframe insertion, with the local BA when delay = 0),
// ba_wait (blocked on the background BA), path (all of the above: the tracking thread's time,
// mean and max) and bg_ba (the background BA's solve time, in its own thread). Run from anywhere:
// the scene is found in the source tree. The machine's load changes the numbers (2 shared cores);
// results: docs/benchmarks.md "Feature mapping".
#include "perception/scan_fixture.hpp"
#include "vbic/perception/feature_mapper.hpp"
#include "vbic/perception/front_end.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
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

}  // namespace

BENCHMARK_MAIN();
