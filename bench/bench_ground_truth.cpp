// Cost of one closest-point query on the true target (scenario::MeshGroundTruth, the metrics'
// ground truth): the loop over every triangle (closest_brute_force, what the metrics used
// before) against the triangle hierarchy (closest), side by side in one run, on each bundled
// target and on a generated 100 k-triangle sphere. Two sets of 1,024 query points: "near",
// within ±1 cm of the surface (map and dense points), and "far", 0.2–1 m off it. The batch
// query on two threads is measured on the near set. Counter "per_query_us" is per point.
// Run from anywhere (the targets are found in the source tree):
//   build/bench/bench_ground_truth --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
// Results: docs/benchmarks.md "Ground truth".
#include "vbic/io/triangle_mesh.hpp"
#include "vbic/scenario/mesh_ground_truth.hpp"

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>

#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace vbic;

const std::vector<std::string> kMeshes = {"blade", "board", "dome", "freeform", "half_cylinder", "pipe", "sphere_100k"};

// A latitude-longitude sphere of radius 0.3 m: 224 × 224 quads, 100,352 triangles (the poles'
// rows hold degenerate ones, as real meshes do).
io::TriangleMesh sphere_100k() {
  constexpr int n = 224;
  io::TriangleMesh mesh;
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      const double theta = M_PI * i / n, phi = 2 * M_PI * j / n;
      const Eigen::Vector3d u(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
      mesh.positions.push_back((0.3 * u).cast<float>());
      mesh.normals.push_back(u.cast<float>());
    }
  }
  const auto at = [&](int i, int j) { return i * (n + 1) + j; };
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      mesh.triangles.emplace_back(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      mesh.triangles.emplace_back(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  }
  return mesh;
}

struct Fixture {
  std::unique_ptr<scenario::MeshGroundTruth> truth;
  std::vector<Eigen::Vector3d> near, far;
  std::size_t triangles = 0;
};

const Fixture& fixture(std::size_t mesh_index) {
  static std::map<std::size_t, Fixture> cache;
  auto it = cache.find(mesh_index);
  if (it != cache.end()) return it->second;
  const std::string& name = kMeshes[mesh_index];
  const io::TriangleMesh mesh = name == "sphere_100k"
                                    ? sphere_100k()
                                    : io::load_mesh(std::string(VBIC_SOURCE_DIR) + "/data/targets/" + name + "/" + name + ".obj");
  geometry::Posed X_WT = geometry::Posed::Identity();
  X_WT.translation() = Eigen::Vector3d(1.0, 0.2, 1.5);
  Fixture f;
  f.truth = std::make_unique<scenario::MeshGroundTruth>(mesh, X_WT);
  f.triangles = mesh.triangles.size();
  std::mt19937_64 rng(mesh_index);
  std::uniform_int_distribution<std::size_t> pick(0, mesh.triangles.size() - 1);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> g(0, 1);
  for (int k = 0; k < 1024; ++k) {
    const Eigen::Vector3i& t = mesh.triangles[pick(rng)];
    double wb = u(rng), wc = u(rng);
    if (wb + wc > 1) wb = 1 - wb, wc = 1 - wc;
    const Eigen::Vector3d a = mesh.positions[t[0]].cast<double>(), b = mesh.positions[t[1]].cast<double>(),
                          c = mesh.positions[t[2]].cast<double>();
    const Eigen::Vector3d on = X_WT * (a + wb * (b - a) + wc * (c - a));
    const Eigen::Vector3d dir = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    f.near.push_back(on + (2 * u(rng) - 1) * 0.01 * dir);
    f.far.push_back(on + (0.2 + 0.8 * u(rng)) * dir);
  }
  return cache.emplace(mesh_index, std::move(f)).first->second;
}

// Args: mesh index, 0 near / 1 far, 0 brute force / 1 hierarchy.
void BM_Closest(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<std::size_t>(state.range(0)));
  const std::vector<Eigen::Vector3d>& points = state.range(1) ? f.far : f.near;
  const bool bvh = state.range(2) != 0;
  std::size_t k = 0;
  for (auto _ : state) {
    const Eigen::Vector3d& p = points[k++ & 1023];
    benchmark::DoNotOptimize(bvh ? f.truth->closest(p) : f.truth->closest_brute_force(p));
  }
  state.SetLabel(kMeshes[static_cast<std::size_t>(state.range(0))] + (state.range(1) ? " far" : " near") +
                 (bvh ? " bvh" : " brute") + " (" + std::to_string(f.triangles) + " triangles)");
  state.counters["per_query_us"] = benchmark::Counter(static_cast<double>(state.iterations()) * 1e-6,
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Closest)->ArgsProduct({{0, 1, 2, 3, 4, 5, 6}, {0, 1}, {0, 1}})->Unit(benchmark::kMicrosecond);

// The 1,024 near points at once, on 1 or 2 threads (wall time: the threads are the point).
void BM_ClosestBatch(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<std::size_t>(state.range(0)));
  const auto threads = static_cast<int>(state.range(1));
  std::vector<Eigen::Vector3d> points;
  for (int r = 0; r < 8; ++r) points.insert(points.end(), f.near.begin(), f.near.end());  // 8,192, enough to split
  for (auto _ : state) benchmark::DoNotOptimize(f.truth->closest(points, threads));
  state.SetLabel(kMeshes[static_cast<std::size_t>(state.range(0))] + " near, " + std::to_string(threads) + " thread(s)");
  state.counters["per_query_us"] = benchmark::Counter(static_cast<double>(state.iterations() * points.size()) * 1e-6,
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ClosestBatch)->ArgsProduct({{4, 6}, {1, 2}})->UseRealTime()->Unit(benchmark::kMillisecond);

// Building the hierarchy (and the loop's triangle list) from the mesh.
void BM_Build(benchmark::State& state) {
  const auto index = static_cast<std::size_t>(state.range(0));
  const io::TriangleMesh mesh = kMeshes[index] == "sphere_100k"
                                    ? sphere_100k()
                                    : io::load_mesh(std::string(VBIC_SOURCE_DIR) + "/data/targets/" + kMeshes[index] + "/" +
                                                    kMeshes[index] + ".obj");
  for (auto _ : state) benchmark::DoNotOptimize(scenario::MeshGroundTruth(mesh, geometry::Posed::Identity()));
  state.SetLabel(kMeshes[index]);
}
BENCHMARK(BM_Build)->Arg(4)->Arg(6)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
