// Cost of the directed projection: index build against cloud size, and cost per footpoint of
// the default method, the paper's DP (selection cylinder) and the full-cloud DP, on the same
// half-cylinder clouds (σ = 2 mm) and the same rays (the full-cloud DP, O(N) per iteration, on
// 16 of them). Run: build/bench/bench_projection; per-footpoint costs are CPU time on one core.
#include "support/synthetic_surfaces.hpp"
#include "vbic/planning/directed_projection.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>

namespace {

using namespace vbic;

const geometry::PointCloud& cloud_of(std::size_t n) {
  static std::map<std::size_t, geometry::PointCloud> cache;
  auto it = cache.find(n);
  if (it == cache.end()) {
    const auto surface = testing::make_half_cylinder(0.3, 0.8);
    testing::CloudOptions o;
    o.points = n;
    o.noise_sigma_m = 0.002;
    o.seed = 3;
    it = cache.emplace(n, testing::sample_cloud(*surface, o)).first;
  }
  return it->second;
}

std::vector<Eigen::Vector3d> rays(int count) {
  std::vector<Eigen::Vector3d> r;
  for (int k = 0; k < count; ++k) {
    const double a = 2 * M_PI * k / count;
    r.emplace_back(0.15 * std::cos(a), 0.2 * std::sin(2 * a), 0.6);
  }
  return r;
}

void BM_IndexBuild(benchmark::State& state) {
  const auto& cloud = cloud_of(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    planning::DirectedProjector p(cloud, -Eigen::Vector3d::UnitZ());
    benchmark::DoNotOptimize(p.scale().median_spacing_m);
  }
  state.counters["points"] = static_cast<double>(cloud.size());
}

void footpoints(benchmark::State& state, planning::ProjectionMethod method) {
  const auto& cloud = cloud_of(static_cast<std::size_t>(state.range(0)));
  planning::ProjectionParams params;
  params.method = method;
  const planning::DirectedProjector p(cloud, -Eigen::Vector3d::UnitZ(), params);
  const auto starts = rays(method == planning::ProjectionMethod::dp_full ? 16 : 200);
  std::size_t k = 0, ok = 0;
  for (auto _ : state) {
    const planning::Footpoint f = p.project(starts[k++ % starts.size()]);
    ok += f.ok();
    benchmark::DoNotOptimize(f.p_WF);
  }
  state.counters["ok_fraction"] = static_cast<double>(ok) / static_cast<double>(state.iterations());
}

void BM_FootpointFit(benchmark::State& s) { footpoints(s, planning::ProjectionMethod::fit); }
void BM_FootpointDp(benchmark::State& s) { footpoints(s, planning::ProjectionMethod::dp); }
void BM_FootpointDpFull(benchmark::State& s) { footpoints(s, planning::ProjectionMethod::dp_full); }

BENCHMARK(BM_IndexBuild)->Arg(10'000)->Arg(100'000)->Arg(1'000'000)->Arg(2'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FootpointFit)->Arg(10'000)->Arg(100'000)->Arg(1'000'000)->Arg(2'000'000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FootpointDp)->Arg(10'000)->Arg(100'000)->Arg(1'000'000)->Arg(2'000'000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FootpointDpFull)->Arg(10'000)->Arg(100'000)->Arg(1'000'000)->Arg(2'000'000)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
