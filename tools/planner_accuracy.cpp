// Accuracy sweep of the projection methods over the analytic surfaces: prints a Markdown
// table (docs/benchmarks.md). Usage: planner_accuracy [points] [sigma_mm] [methods...]
#include "support/projection_metrics.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
  using namespace vbic;
  const std::size_t points = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 100000;
  const double sigma = (argc > 2 ? std::atof(argv[2]) : 2.0) * 1e-3;
  std::vector<planning::ProjectionMethod> methods;
  for (int i = 3; i < argc; ++i) methods.push_back(planning::parse_projection_method(argv[i]));
  if (methods.empty()) methods = {planning::ProjectionMethod::fit, planning::ProjectionMethod::dp};

  struct Condition { const char* name; double gradient, uniform, clustered; };
  const Condition conditions[] = {{"clean", 1, 0, 0}, {"10x density", 10, 0, 0},
                                  {"5% uniform outliers", 1, 0.05, 0}, {"5% clustered outliers", 1, 0, 0.05}};
  std::printf("| surface | condition | method | ok of hitting | non-ok of missing | back-side | RMS along ray (mm) | max (mm) | normal mean (deg) | normal max (deg) | us/footpoint |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& surface : testing::standard_surfaces()) {
    for (const auto& c : conditions) {
      testing::CloudOptions o;
      o.points = points;
      o.noise_sigma_m = sigma;
      o.density_gradient = c.gradient;
      o.uniform_outlier_fraction = c.uniform;
      o.clustered_outlier_fraction = c.clustered;
      o.seed = 7;
      const geometry::PointCloud cloud = testing::sample_cloud(*surface, o);
      for (auto method : methods) {
        planning::ProjectionParams p;
        p.method = method;
        const auto m = testing::measure_projection(*surface, cloud, p);
        std::printf("| %s | %s | %s | %d/%d | %d/%d | %d | %.3f | %.3f | %.2f | %.2f | %.1f |\n",
                    surface->name().c_str(), c.name, std::string(planning::to_string(method)).c_str(),
                    m.hitting_ok, m.hitting_rays, m.missing_rays - m.missing_ok, m.missing_rays, m.back_side,
                    m.rms_along_ray_m * 1e3, m.max_along_ray_m * 1e3, m.normal_mean_deg, m.normal_max_deg,
                    m.seconds_per_footpoint * 1e6);
        if (std::getenv("VBIC_VERBOSE")) {
          std::printf("|   | iterations %.1f | spacing %.2f mm, noise %.2f mm |", m.mean_iterations,
                      m.scale.median_spacing_m * 1e3, m.scale.noise_m * 1e3);
          for (const auto& [k, v] : m.status_counts) std::printf(" %s=%d", k.c_str(), v);
          std::printf("\n");
        }
        std::fflush(stdout);
      }
    }
  }
  return 0;
}
