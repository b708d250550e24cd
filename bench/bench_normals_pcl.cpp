// Normals at the footpoints: the planner's (local surface fit) against PCL's k-nearest
// tangent-plane estimate (pcl::NormalEstimation, Rusu), with k = 30 as in the paper and a
// larger k. Prints an accuracy table, then times both with Google Benchmark.
#include "support/synthetic_surfaces.hpp"
#include "vbic/planning/directed_projection.hpp"

#include <benchmark/benchmark.h>
#include <pcl/features/normal_3d.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstdio>

namespace {

using namespace vbic;

struct Setup {
  std::unique_ptr<testing::Surface> surface = testing::make_half_cylinder(0.3, 0.8);
  geometry::PointCloud cloud;
  pcl::PointCloud<pcl::PointXYZ>::Ptr pcl_cloud{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  std::vector<Eigen::Vector3d> starts;
  std::vector<Eigen::Vector3d> truth_point, truth_normal;
  Setup() {
    testing::CloudOptions o;
    o.points = 100000;
    o.noise_sigma_m = 0.002;
    o.seed = 3;
    cloud = testing::sample_cloud(*surface, o);
    for (const auto& p : cloud.points) pcl_cloud->push_back(pcl::PointXYZ(float(p.x()), float(p.y()), float(p.z())));
    tree.setInputCloud(pcl_cloud);
    for (int k = 0; k < 200; ++k) {
      const double a = 2 * M_PI * k / 200;
      const Eigen::Vector3d s(0.15 * std::cos(a), 0.2 * std::sin(2 * a), 0.6);
      const auto hit = surface->intersect(s, -Eigen::Vector3d::UnitZ());
      starts.push_back(s);
      truth_point.push_back(s - hit->t * Eigen::Vector3d::UnitZ());
      truth_normal.push_back(hit->normal);
    }
  }
};

Setup& setup() {
  static Setup s;
  return s;
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b)))) * 180 / M_PI;
}

// PCL normal at the true footpoint from its k nearest cloud points.
Eigen::Vector3d pcl_normal(int k, const Eigen::Vector3d& at) {
  Setup& s = setup();
  std::vector<int> ids(static_cast<std::size_t>(k));
  std::vector<float> d2(static_cast<std::size_t>(k));
  s.tree.nearestKSearch(pcl::PointXYZ(float(at.x()), float(at.y()), float(at.z())), k, ids, d2);
  Eigen::Vector4f plane;
  float curvature = 0;
  pcl::computePointNormal(*s.pcl_cloud, ids, plane, curvature);
  return plane.head<3>().cast<double>();
}

void print_accuracy() {
  Setup& s = setup();
  const planning::DirectedProjector projector(s.cloud, -Eigen::Vector3d::UnitZ());
  double ours_sum = 0, ours_max = 0;
  std::map<int, std::pair<double, double>> pcl_err;
  for (std::size_t i = 0; i < s.starts.size(); ++i) {
    const auto f = projector.project(s.starts[i]);
    const double e = angle_deg(f.n_WF, s.truth_normal[i]);
    ours_sum += e;
    ours_max = std::max(ours_max, e);
    for (int k : {30, 100, 300}) {
      const double ep = angle_deg(pcl_normal(k, s.truth_point[i]), s.truth_normal[i]);
      pcl_err[k].first += ep;
      pcl_err[k].second = std::max(pcl_err[k].second, ep);
    }
  }
  const double n = static_cast<double>(s.starts.size());
  std::printf("| normals at 200 footpoints, half-cylinder, 100 k points, sigma 2 mm | mean (deg) | max (deg) |\n|---|---|---|\n");
  std::printf("| vbic fit (default) | %.2f | %.2f |\n", ours_sum / n, ours_max);
  for (const auto& [k, e] : pcl_err) std::printf("| pcl::NormalEstimation k = %d | %.2f | %.2f |\n", k, e.first / n, e.second);
}

void BM_PclNormalK30(benchmark::State& state) {
  Setup& s = setup();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(pcl_normal(static_cast<int>(state.range(0)), s.truth_point[i++ % 200]));
}
void BM_VbicFootpointAndNormal(benchmark::State& state) {
  Setup& s = setup();
  const planning::DirectedProjector projector(s.cloud, -Eigen::Vector3d::UnitZ());
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(projector.project(s.starts[i++ % 200]).n_WF);
}
BENCHMARK(BM_PclNormalK30)->Arg(30)->Arg(300)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_VbicFootpointAndNormal)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  print_accuracy();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
