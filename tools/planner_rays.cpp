// Per-ray dump of the default projection on one analytic surface and condition, for
// diagnosing the accuracy sweep's worst rays. Usage: planner_rays SURFACE CONDITION [points] [seed] [all]
// CONDITION: clean, gradient, uniform, clustered. Prints the rays whose footpoint error or
// normal error is large, or whose status is not ok while the ray hits at <= 75 deg.
#include "support/synthetic_surfaces.hpp"
#include "vbic/planning/directed_projection.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>

int main(int argc, char** argv) {
  using namespace vbic;
  if (argc < 3) return 2;
  const std::string name = argv[1], cond = argv[2];
  const std::size_t points = argc > 3 ? std::strtoul(argv[3], nullptr, 10) : 100000;
  const std::uint64_t seed = argc > 4 ? std::strtoull(argv[4], nullptr, 10) : 7;
  const bool all = argc > 5;
  for (const auto& surface : testing::standard_surfaces()) {
    if (surface->name() != name) continue;
    testing::CloudOptions o;
    o.points = points;
    o.noise_sigma_m = 0.002;
    o.seed = seed;
    if (cond == "gradient") o.density_gradient = 10;
    if (cond == "uniform") o.uniform_outlier_fraction = 0.05;
    if (cond == "clustered") o.clustered_outlier_fraction = 0.05;
    const geometry::PointCloud cloud = testing::sample_cloud(*surface, o);
    const Eigen::Vector3d d = surface->view_direction().normalized();
    const Eigen::Vector3d e1 = d.unitOrthogonal(), e2 = d.cross(e1);
    const double extent = surface->safe_radius();
    const planning::DirectedProjector projector(cloud, d);
    std::printf("spacing %.3f mm noise %.3f mm rho %.3f mm\n", projector.scale().median_spacing_m * 1e3,
                projector.scale().noise_m * 1e3, projector.params().cylinder_radius_m * 1e3);
    for (int i = 0; i < 21; ++i) {
      for (int j = 0; j < 21; ++j) {
        const double x = -extent + 2 * extent * i / 20, y = -extent + 2 * extent * j / 20;
        const Eigen::Vector3d s = surface->view_origin() + x * e1 + y * e2;
        const auto hit = surface->intersect(s, d);
        const char* only = std::getenv("RAY");
        if (only && std::to_string(i) + "," + std::to_string(j) != only) continue;
        const planning::Footpoint fp = projector.project(s);
        if (!hit) {
          if (fp.ok() || all) std::printf("MISS ray %d,%d reported %s\n", i, j, std::string(to_string(fp.status)).c_str());
          continue;
        }
        const double inc = std::acos(std::min(1.0, std::abs(hit->normal.dot(d)))) * 180 / std::numbers::pi;
        if (inc > 75) continue;
        if (!fp.ok()) {
          std::printf("ray %d,%d (%.4f,%.4f) inc %.1f status %s pts %d it %d\n", i, j, x, y, inc,
                      std::string(to_string(fp.status)).c_str(), fp.points_used, fp.iterations);
          continue;
        }
        const double err = fp.ray_parameter - hit->t;
        const double ang = std::acos(std::clamp(fp.n_WF.dot(hit->normal), -1.0, 1.0)) * 180 / std::numbers::pi;
        if (all || std::abs(err) > 1.5e-3 || ang > 3.0)
          std::printf("ray %d,%d (%.4f,%.4f) inc %.1f err %.3f mm normal %.2f deg pts %d it %d\n", i, j, x, y, inc,
                      err * 1e3, ang, fp.points_used, fp.iterations);
      }
    }
  }
  return 0;
}
