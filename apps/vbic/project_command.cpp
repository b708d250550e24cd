// vbic project: load a cloud, project a curve along a direction, write footpoints and normals.
#include "commands.hpp"

#include "vbic/io/atomic_file.hpp"
#include "vbic/io/point_cloud_io.hpp"
#include "vbic/planning/curve_plane.hpp"
#include "vbic/planning/curve_projection.hpp"
#include "vbic/planning/curve_sampling.hpp"
#include "vbic/planning/curve_spec.hpp"
#include "vbic/planning/directed_projection.hpp"
#include "vbic/planning/projection_table.hpp"

#include <cerrno>
#include <system_error>
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <exception>
#include <thread>

namespace vbic::app {
namespace {

struct ProjectOptions {
  std::string cloud;
  std::string origin;
  std::string direction;
  std::string up;
  std::string curve;
  int samples = 100;
  double spacing = 0;
  std::string method = "fit";
  std::string out;
  int threads = 1;
};

Eigen::Vector3d parse_vector(const std::string& text, const char* option) {
  Eigen::Vector3d v;
  std::istringstream in(text);
  std::string part;
  int k = 0;
  while (std::getline(in, part, ',')) {
    if (k == 3) break;
    std::size_t used = 0;
    double value = 0;
    try {
      value = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < part.size() && std::isspace(static_cast<unsigned char>(part[used]))) ++used;
    if (used == 0 || used != part.size() || !std::isfinite(value)) {
      throw std::invalid_argument(std::string(option) + ": '" + part + "' is not a finite number (expected X,Y,Z)");
    }
    v[k++] = value;
  }
  if (k != 3 || in.rdbuf()->in_avail() > 0 || std::count(text.begin(), text.end(), ',') != 2) {
    throw std::invalid_argument(std::string(option) + ": expected three comma-separated numbers X,Y,Z, got '" + text + "'");
  }
  return v;
}

int run_project(const ProjectOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::Vector3d origin = parse_vector(o.origin, "--origin");
  const Eigen::Vector3d direction = parse_vector(o.direction, "--direction");
  std::optional<Eigen::Vector3d> up;
  if (!o.up.empty()) up = parse_vector(o.up, "--up");
  const planning::CurvePlane plane = planning::make_curve_plane(origin, direction, up);

  const planning::CurveSpec spec = planning::parse_curve_spec(o.curve);
  std::vector<Eigen::Vector2d> polyline;
  if (spec.kind == "polyline") {
    std::ifstream in(spec.path);
    if (!in) throw std::runtime_error("--curve: cannot open polyline file '" + spec.path + "'");
    polyline = planning::parse_polyline_csv(in, spec.path);
  }
  const std::unique_ptr<planning::Curve> curve = planning::make_curve(spec, polyline);
  const std::vector<planning::CurveSample> samples =
      o.spacing > 0 ? planning::sample_by_spacing(*curve, o.spacing) : planning::sample_by_count(*curve, o.samples);

  planning::ProjectionParams params;
  params.method = planning::parse_projection_method(o.method);

  const geometry::PointCloud cloud = io::read_point_cloud(o.cloud);
  const auto t_loaded = std::chrono::steady_clock::now();
  // The projector names what is wrong with the cloud; the user needs the file too.
  const planning::DirectedProjector projector = [&] {
    try {
      return planning::DirectedProjector(cloud, plane.direction, params);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("--cloud '" + o.cloud + "': " + e.what());
    }
  }();
  const auto t_indexed = std::chrono::steady_clock::now();

  // Footpoints are independent: the threads share the samples, the output does not depend on them.
  const planning::CurveProjection projection = planning::project_curve(samples, plane, projector, nullptr, o.threads);
  const std::vector<planning::Footpoint>& footpoints = projection.footpoints;
  const auto t_projected = std::chrono::steady_clock::now();

  const auto write = [&](std::ostream& out) {
    planning::write_projection_table(out, projection.theta, projection.starts_W, footpoints);
  };
  if (o.out.empty()) {
    errno = 0;
    write(std::cout);
    std::cout.flush();
    // A full disk or a closed pipe behind stdout is an I/O error (exit 3), never a silent success.
    if (!std::cout) {
      throw std::system_error(std::error_code(errno != 0 ? errno : EIO, std::generic_category()),
                              "writing the footpoints to stdout failed");
    }
  } else {
    io::write_file_atomically(o.out, write);
  }
  const auto t_done = std::chrono::steady_clock::now();

  std::map<std::string, int> counts;
  for (const auto& f : footpoints) ++counts[std::string(planning::to_string(f.status))];
  const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  std::string summary;
  for (const auto& [status, n] : counts) summary += status + "=" + std::to_string(n) + " ";
  std::fprintf(stderr,
               "vbic project: %zu samples: %s| cloud %zu points, spacing %.2f mm | load %.0f ms, index %.0f ms, "
               "project %.0f ms, write %.0f ms, total %.0f ms\n",
               samples.size(), summary.c_str(), cloud.size(), projector.scale().median_spacing_m * 1e3,
               ms(t0, t_loaded), ms(t_loaded, t_indexed), ms(t_indexed, t_projected), ms(t_projected, t_done),
               ms(t0, t_done));
  return 0;
}

}  // namespace

std::function<int()> add_project_command(CLI::App& app) {
  auto options = std::make_shared<ProjectOptions>();
  CLI::App* cmd = app.add_subcommand("project", "Project a 2D curve onto a point cloud along a direction");
  cmd->add_option("--cloud", options->cloud, "Point cloud: .ply (ASCII/binary), .pcd, .xyz or .txt")->required();
  cmd->add_option("--origin", options->origin, "Curve-plane origin X,Y,Z (m)")->required();
  cmd->add_option("--direction", options->direction, "Projection direction NX,NY,NZ")->required();
  cmd->add_option("--up", options->up, "Up hint UX,UY,UZ (default world z, or y when |n.z| > 0.9)");
  cmd->add_option("--curve", options->curve,
                  "circle:r=R | ellipse:a=A,b=B | line:length=L | lemniscate:a=A | "
                  "raster:width=W,height=H,lines=N | polyline:FILE.csv")->required();
  cmd->add_option("--samples", options->samples, "Number of curve samples")->check(CLI::Range(2, 10'000'000));
  cmd->add_option("--spacing", options->spacing, "Sample by arc length instead, this far apart (m)")
      ->check(kPositive);
  cmd->add_option("--method", options->method, "fit (default, local surface fit), dp (the paper's), dp_full")
      ->check(CLI::IsMember({"fit", "dp", "dp_full", "dp-full"}));
  cmd->add_option("--threads", options->threads, "Worker threads (results do not depend on it)")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--out", options->out, "Output CSV (written atomically); stdout if omitted");
  return [options] { return run_project(*options); };
}

}  // namespace vbic::app
