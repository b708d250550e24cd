// PCL baselines on the same rays as the planner: normals from PCL's k-nearest tangent plane
// (pcl::NormalEstimation, Rusu; k = 30 as in the paper, and larger), and footpoints from a
// moving-least-squares surface (pcl::MLSResult, order 2) intersected with the ray, seeded by
// the paper's DP footpoint. Prints accuracy tables, then times them with Google Benchmark.
#include "support/synthetic_surfaces.hpp"
#include "vbic/planning/directed_projection.hpp"

#include <benchmark/benchmark.h>
#include <pcl/features/normal_3d.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/surface/mls.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstdio>
#include <functional>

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

struct MlsFootpoint {
  bool ok = false;
  double t = 0;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};

// MLS surface around the cloud point nearest `seed`, intersected with the ray start + t d by
// Newton's method on w(t) − z(u(t), v(t)) in the MLS frame.
MlsFootpoint mls_footpoint(const Eigen::Vector3d& start, const Eigen::Vector3d& d, const Eigen::Vector3d& seed,
                           double radius) {
  Setup& s = setup();
  std::vector<int> nearest(1);
  std::vector<float> d2(1);
  s.tree.nearestKSearch(pcl::PointXYZ(float(seed.x()), float(seed.y()), float(seed.z())), 1, nearest, d2);
  pcl::Indices nn;
  std::vector<float> nd2;
  s.tree.radiusSearch((*s.pcl_cloud)[nearest[0]], radius, nn, nd2);
  pcl::MLSResult mls;
  mls.computeMLSSurface<pcl::PointXYZ>(*s.pcl_cloud, nearest[0], nn, radius, 2);
  MlsFootpoint out;
  if (!mls.valid || mls.num_neighbors < 6) return out;
  double t = (seed - start).dot(d);
  for (int it = 0; it < 8; ++it) {
    const Eigen::Vector3d x = start + t * d - mls.mean;
    const double u = x.dot(mls.u_axis), v = x.dot(mls.v_axis), w = x.dot(mls.plane_normal);
    const auto z = mls.getPolynomialPartialDerivative(u, v);
    const double f = w - z.z;
    const double df = d.dot(mls.plane_normal) - z.z_u * d.dot(mls.u_axis) - z.z_v * d.dot(mls.v_axis);
    if (std::abs(df) < 1e-9) return out;
    t -= f / df;
  }
  const Eigen::Vector3d x = start + t * d - mls.mean;
  const auto z = mls.getPolynomialPartialDerivative(x.dot(mls.u_axis), x.dot(mls.v_axis));
  out.normal = (mls.plane_normal - z.z_u * mls.u_axis - z.z_v * mls.v_axis).normalized();
  if (out.normal.dot(d) > 0) out.normal = -out.normal;
  out.t = t;
  out.ok = std::isfinite(t);
  return out;
}

void print_mls_accuracy() {
  Setup& s = setup();
  planning::ProjectionParams dp;
  dp.method = planning::ProjectionMethod::dp;
  const planning::DirectedProjector paper(s.cloud, -Eigen::Vector3d::UnitZ(), dp);
  const planning::DirectedProjector ours(s.cloud, -Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d d = -Eigen::Vector3d::UnitZ();
  std::printf("\n| footpoints on 200 rays, half-cylinder, 100 k points, sigma 2 mm | rays ok | RMS along ray (mm) | normal mean (deg) |\n|---|---|---|---|\n");
  const auto report = [&](const char* name, const std::function<MlsFootpoint(std::size_t)>& f) {
    double sq = 0, ang = 0;
    int n = 0;
    for (std::size_t i = 0; i < s.starts.size(); ++i) {
      const MlsFootpoint r = f(i);
      if (!r.ok) continue;
      const double t_true = (s.truth_point[i] - s.starts[i]).dot(d);
      sq += (r.t - t_true) * (r.t - t_true);
      ang += angle_deg(r.normal, s.truth_normal[i]);
      ++n;
    }
    std::printf("| %s | %d/%zu | %.3f | %.2f |\n", name, n, s.starts.size(), std::sqrt(sq / std::max(n, 1)) * 1e3, ang / std::max(n, 1));
  };
  const auto from = [](const planning::Footpoint& fp) {
    MlsFootpoint r;
    r.ok = fp.ok();
    r.t = fp.ray_parameter;
    r.normal = fp.n_WF;
    return r;
  };
  report("vbic fit (default)", [&](std::size_t i) { return from(ours.project(s.starts[i])); });
  report("vbic dp (the paper's)", [&](std::size_t i) { return from(paper.project(s.starts[i])); });
  for (double radius : {0.01, 0.02, 0.04}) {
    char name[96];
    std::snprintf(name, sizeof name, "pcl::MLSResult order 2, radius %.0f mm, seeded by dp", radius * 1e3);
    report(name, [&](std::size_t i) {
      const planning::Footpoint seed = paper.project(s.starts[i]);
      if (!seed.ok()) return MlsFootpoint{};
      return mls_footpoint(s.starts[i], d, seed.p_WF, radius);
    });
  }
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

void BM_PclMlsFootpoint(benchmark::State& state) {
  Setup& s = setup();
  std::size_t i = 0;
  const Eigen::Vector3d d = -Eigen::Vector3d::UnitZ();
  for (auto _ : state) {
    const std::size_t k = i++ % 200;
    benchmark::DoNotOptimize(mls_footpoint(s.starts[k], d, s.truth_point[k], 1e-3 * static_cast<double>(state.range(0))).t);
  }
}
// Argument: the MLS radius in mm. The cost excludes the DP seed (about 40 µs, see bench_projection).
BENCHMARK(BM_PclMlsFootpoint)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  print_accuracy();
  print_mls_accuracy();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
