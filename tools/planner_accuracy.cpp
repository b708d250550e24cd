// Accuracy sweep of the projection methods over the analytic surfaces: prints a Markdown
// table (docs/benchmarks.md). Usage: planner_accuracy [points] [sigma_mm] [methods...]
//   planner_accuracy hard [points] [methods...]: the hard shapes (issue 18), sharp curvature
//   (ridges and cylinders of radius 3-10 cm, normal swinging ±40°) and a thin plate (faces 5 mm
//   apart), each at σ = 0.25, 0.5, 1, 1.5 and 2 mm, and an egg crate nobody tuned on.
#include "support/projection_metrics.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <string>
#include <utility>

namespace {

using namespace vbic;

constexpr const char* kUsage =
    "usage: planner_accuracy [points] [sigma_mm] [fit|dp|dp_full ...]\n"
    "       planner_accuracy hard [points] [fit|dp|dp_full ...]\n";

// A whole number of points in [100, 1e8], or std::invalid_argument naming the text.
std::size_t parse_points(const char* text) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !(v >= 100 && v <= 1e8) || v != std::floor(v)) {
    throw std::invalid_argument(std::string("points: expected a whole number in [100, 1e8], got '") + text + "'");
  }
  return static_cast<std::size_t>(v);
}

// σ in millimetres, finite and in [0, 100].
double parse_sigma_mm(const char* text) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !(v >= 0 && v <= 100)) {
    throw std::invalid_argument(std::string("sigma_mm: expected a number in [0, 100], got '") + text + "'");
  }
  return v;
}

void print_header() {
  std::printf("| surface | condition | method | ok of hitting | non-ok of missing | back-side | RMS along ray (mm) | max (mm) | normal mean (deg) | normal max (deg) | us/footpoint |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
}

void print_row(const std::string& surface, const char* condition, planning::ProjectionMethod method,
               const testing::ProjectionMetrics& m) {
  std::printf("| %s | %s | %s | %d/%d | %d/%d | %d | %.3f | %.3f | %.2f | %.2f | %.1f |\n", surface.c_str(),
              condition, std::string(planning::to_string(method)).c_str(), m.hitting_ok, m.hitting_rays,
              m.missing_rays - m.missing_ok, m.missing_rays, m.back_side, m.rms_along_ray_m * 1e3,
              m.max_along_ray_m * 1e3, m.normal_mean_deg, m.normal_max_deg, m.seconds_per_footpoint * 1e6);
  if (std::getenv("VBIC_VERBOSE")) {
    std::printf("|   | iterations %.1f | spacing %.2f mm, noise %.2f mm | normal error per axis %.2f deg RMS, reported sigma %.2f deg |",
                m.mean_iterations, m.scale.median_spacing_m * 1e3, m.scale.noise_m * 1e3, m.normal_err_axis_rms_deg,
                m.normal_sigma_mean_deg);
    for (const auto& [k, v] : m.status_counts) std::printf(" %s=%d", k.c_str(), v);
    std::printf("\n");
  }
  std::fflush(stdout);
}

int hard_sweep(int argc, char** argv) {
  const std::size_t points = argc > 2 ? parse_points(argv[2]) : 100000;
  std::vector<planning::ProjectionMethod> methods;
  for (int i = 3; i < argc; ++i) methods.push_back(planning::parse_projection_method(argv[i]));
  if (methods.empty()) methods = {planning::ProjectionMethod::fit};
  std::vector<std::pair<std::string, std::unique_ptr<testing::Surface>>> surfaces;
  for (double R : {0.03, 0.05, 0.10}) surfaces.emplace_back("", testing::make_ridges(0.4, R, 40));
  for (const char* R : {"30", "50", "100"}) {
    surfaces.emplace_back(std::string("half_cylinder_R") + R + "mm", testing::make_half_cylinder(std::atof(R) * 1e-3, 0.4));
  }
  surfaces.emplace_back("", testing::make_thin_plate(0.8, 0.005));
  surfaces.emplace_back("", testing::make_egg_crate(0.4, 0.05, 40));  // untuned
  print_header();
  for (const auto& [label, surface] : surfaces) {
    const std::string name = label.empty() ? surface->name() : label;
    for (double sigma_mm : {0.25, 0.5, 1.0, 1.5, 2.0}) {
      testing::CloudOptions o;
      o.points = points;
      o.noise_sigma_m = sigma_mm * 1e-3;
      o.seed = 7;
      const geometry::PointCloud cloud = testing::sample_cloud(*surface, o);
      char condition[32];
      std::snprintf(condition, sizeof condition, "sigma %.2f mm", sigma_mm);
      for (auto method : methods) {
        planning::ProjectionParams p;
        p.method = method;
        print_row(name, condition, method, testing::measure_projection(*surface, cloud, p));
      }
    }
  }
  return 0;
}


int run(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "hard") == 0) return hard_sweep(argc, argv);
  const std::size_t points = argc > 1 ? parse_points(argv[1]) : 100000;
  const double sigma = (argc > 2 ? parse_sigma_mm(argv[2]) : 2.0) * 1e-3;
  std::vector<planning::ProjectionMethod> methods;
  for (int i = 3; i < argc; ++i) methods.push_back(planning::parse_projection_method(argv[i]));
  if (methods.empty()) methods = {planning::ProjectionMethod::fit, planning::ProjectionMethod::dp};

  struct Condition { const char* name; double gradient, uniform, clustered; };
  const Condition conditions[] = {{"clean", 1, 0, 0}, {"10x density", 10, 0, 0},
                                  {"5% uniform outliers", 1, 0.05, 0}, {"5% clustered outliers", 1, 0, 0.05}};
  print_header();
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
        print_row(surface->name(), c.name, method, testing::measure_projection(*surface, cloud, p));
      }
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "planner_accuracy: %s\n%s", e.what(), kUsage);
    return 2;
  }
}
