// Samples an analytic surface into a PLY cloud.
// Usage: make_synthetic_cloud SURFACE OUT.ply [points] [sigma_mm] [uniform_outlier_%] [seed]
// SURFACE is one of the names printed when it is missing (plane, half_cylinder, ...).
#include "support/synthetic_surfaces.hpp"
#include "vbic/io/point_cloud_io.hpp"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

int main(int argc, char** argv) {
  using namespace vbic;
  const auto surfaces = testing::standard_surfaces();
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s SURFACE OUT.ply [points] [sigma_mm] [uniform_outlier_%%] [seed]\nsurfaces:", argv[0]);
    for (const auto& s : surfaces) std::fprintf(stderr, " %s", s->name().c_str());
    std::fprintf(stderr, "\n");
    return 2;
  }
  const testing::Surface* surface = nullptr;
  for (const auto& s : surfaces) if (s->name() == argv[1]) surface = s.get();
  if (!surface) {
    std::fprintf(stderr, "unknown surface '%s'\n", argv[1]);
    return 2;
  }
  testing::CloudOptions o;
  o.points = argc > 3 ? std::strtoul(argv[3], nullptr, 10) : 100000;
  o.noise_sigma_m = (argc > 4 ? std::atof(argv[4]) : 1.0) * 1e-3;
  o.uniform_outlier_fraction = (argc > 5 ? std::atof(argv[5]) : 0.0) * 1e-2;
  o.seed = argc > 6 ? std::strtoull(argv[6], nullptr, 10) : 1;
  try {
    io::write_point_cloud_ply(argv[2], testing::sample_cloud(*surface, o));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
