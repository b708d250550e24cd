// The data of the paper's Figs. 4 and 5 (tools/paper_figures.sh draws them), on analytic
// surfaces whose true crossings and normals are known (tests/support/synthetic_surfaces.hpp).
//
//   paper_projection fig4 OUTDIR [--quick]
//     Curves projected onto heterogeneous surfaces with density changes, noise and outliers,
//     by `fit` and by the paper's `dp`. Per case: OUTDIR/fig4_<case>_cloud.ply and, per method,
//     OUTDIR/fig4_<case>_<method>.csv (every sample: its start, status, footpoint, the true
//     crossing, the error along the ray and the normal's error). OUTDIR/fig4_summary.csv: one
//     row per case and method, the errors the figure prints.
//   paper_projection fig5 OUTDIR [--quick]
//     One footpoint of `dp` on a pipe, whose back side lies inside the selection cylinder,
//     traced (planning/projection_trace.hpp), with the default cylinder and with one of 2 cm
//     (tag "_wide"): OUTDIR/fig5<tag>_points.csv (the cylinder's points, the cut that removed
//     each and when), fig5<tag>_iterations.csv (ξ_test, ξ_proj, |C_k|, the thresholds),
//     fig5<tag>_summary.csv (the true crossing and the footpoints of dp and fit) and
//     fig5_cloud.ply (the pipe).
// --quick: smaller clouds (20 000 points instead of 100 000) and fewer samples, for the test.
#include "support/synthetic_surfaces.hpp"
#include "vbic/io/point_cloud_io.hpp"
#include "vbic/planning/curve_plane.hpp"
#include "vbic/planning/curve_projection.hpp"
#include "vbic/planning/curve_sampling.hpp"
#include "vbic/planning/curve_spec.hpp"
#include "vbic/planning/directed_projection.hpp"
#include "vbic/planning/projection_trace.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

namespace {

using namespace vbic;
namespace fs = std::filesystem;
constexpr double kDeg = 180.0 / std::numbers::pi;

struct Case {
  const char* name;
  std::unique_ptr<testing::Surface> surface;
  testing::CloudOptions cloud;
  const char* curve;
  const char* condition;  // what the figure says of the cloud
};

std::vector<Case> fig4_cases(std::size_t points) {
  const auto opts = [points](double sigma_mm, double gradient, double uniform, double clustered) {
    testing::CloudOptions o;
    o.points = points;
    o.noise_sigma_m = sigma_mm * 1e-3;
    o.density_gradient = gradient;
    o.uniform_outlier_fraction = uniform;
    o.clustered_outlier_fraction = clustered;
    o.seed = 7;
    return o;
  };
  std::vector<Case> c;
  c.push_back({"board30", testing::make_board(0.8, 30), opts(1, 10, 0, 0), "circle:r=0.2", "sigma 1 mm; density x10 across"});
  c.push_back({"half_cylinder", testing::make_half_cylinder(0.3, 0.8), opts(1, 10, 0, 0), "lemniscate:a=0.18",
               "sigma 1 mm; density x10 across"});
  c.push_back({"saddle", testing::make_saddle(0.8, 0.6), opts(2, 1, 0.05, 0), "raster:width=0.4,height=0.4,lines=5",
               "sigma 2 mm; 5% uniform outliers"});
  c.push_back({"sphere", testing::make_sphere(0.25), opts(1, 1, 0, 0.05), "circle:r=0.15", "sigma 1 mm; 5% clustered outliers"});
  c.push_back({"pipe", testing::make_full_cylinder(0.15, 0.8), opts(1, 10, 0, 0), "ellipse:a=0.08,b=0.3",
               "sigma 1 mm; density x10; back side"});
  c.push_back({"thin_plate", testing::make_thin_plate(0.8, 0.005), opts(1, 1, 0, 0), "lemniscate:a=0.25",
               "sigma 1 mm; two faces 5 mm apart"});
  return c;
}

int fig4(const fs::path& out, bool quick) {
  const std::size_t points = quick ? 20000 : 100000;
  const int samples = quick ? 60 : 200;
  std::ofstream summary(out / "fig4_summary.csv");
  summary << "case,condition,curve,method,points,samples,ok,rms_along_ray_mm,max_along_ray_mm,normal_mean_deg,"
             "normal_max_deg\n";
  for (const Case& c : fig4_cases(points)) {
    const geometry::PointCloud cloud = testing::sample_cloud(*c.surface, c.cloud);
    io::write_point_cloud_ply(out / (std::string("fig4_") + c.name + "_cloud.ply"), cloud);
    const Eigen::Vector3d d = c.surface->view_direction().normalized();
    const planning::CurvePlane plane = planning::make_curve_plane(c.surface->view_origin(), d);
    const auto curve = planning::make_curve(planning::parse_curve_spec(c.curve));
    const auto curve_samples = planning::sample_by_count(*curve, samples);
    for (const auto method : {planning::ProjectionMethod::fit, planning::ProjectionMethod::dp}) {
      planning::ProjectionParams params;
      params.method = method;
      const planning::DirectedProjector projector(cloud, d, params);
      const planning::CurveProjection p = planning::project_curve(curve_samples, plane, projector);
      const std::string m(planning::to_string(method));
      std::ofstream csv(out / (std::string("fig4_") + c.name + "_" + m + ".csv"));
      csv << "k,des_x,des_y,des_z,status,foot_x,foot_y,foot_z,true_x,true_y,true_z,err_along_ray_mm,normal_err_deg\n";
      csv.precision(9);
      int ok = 0;
      double sum_sq = 0, max_err = 0, sum_normal = 0, max_normal = 0;
      for (std::size_t k = 0; k < p.footpoints.size(); ++k) {
        const planning::Footpoint& f = p.footpoints[k];
        const Eigen::Vector3d& s = p.starts_W[k];
        const auto hit = c.surface->intersect(s, d);
        const Eigen::Vector3d t = hit ? Eigen::Vector3d(s + hit->t * d) : Eigen::Vector3d::Constant(NAN);
        double err_mm = NAN, normal_deg = NAN;
        if (f.ok() && hit) {
          err_mm = (f.ray_parameter - hit->t) * 1e3;
          normal_deg = std::acos(std::clamp(f.n_WF.dot(hit->normal), -1.0, 1.0)) * kDeg;
          ++ok;
          sum_sq += err_mm * err_mm;
          max_err = std::max(max_err, std::abs(err_mm));
          sum_normal += normal_deg;
          max_normal = std::max(max_normal, normal_deg);
        }
        csv << k << ',' << s.x() << ',' << s.y() << ',' << s.z() << ',' << planning::to_string(f.status) << ','
            << f.p_WF.x() << ',' << f.p_WF.y() << ',' << f.p_WF.z() << ',' << t.x() << ',' << t.y() << ',' << t.z()
            << ',' << err_mm << ',' << normal_deg << '\n';
      }
      char row[512];
      std::snprintf(row, sizeof row, "%s,\"%s\",\"%s\",%s,%zu,%zu,%d,%.6f,%.6f,%.6f,%.6f\n", c.name, c.condition, c.curve,
                    m.c_str(), cloud.size(), p.footpoints.size(), ok, ok ? std::sqrt(sum_sq / ok) : NAN, max_err,
                    ok ? sum_normal / ok : NAN, max_normal);
      summary << row;
      std::fputs(row, stdout);
    }
  }
  return 0;
}

const char* cut_name(planning::DirectedProjectionTrace::Cut cut) {
  using Cut = planning::DirectedProjectionTrace::Cut;
  switch (cut) {
    case Cut::kept: return "kept";
    case Cut::weight: return "weight";
    case Cut::distance: return "distance";
    case Cut::weight_and_distance: return "weight_and_distance";
  }
  return "unknown";
}

// One traced dp footpoint into OUTDIR/fig5<tag>_{points,iterations,summary}.csv.
void trace_one(const fs::path& out, const std::string& tag, const geometry::PointCloud& cloud,
               const testing::Surface& surface, const Eigen::Vector3d& start, double cylinder_radius_m) {
  const Eigen::Vector3d d = surface.view_direction().normalized();
  planning::ProjectionParams params;
  params.method = planning::ProjectionMethod::dp;
  params.cylinder_radius_m = cylinder_radius_m;  // 0: the default, 4 spacings
  const planning::DirectedProjector dp(cloud, d, params);
  planning::DirectedProjectionTrace trace;
  const planning::Footpoint f = dp.project(start, &trace);
  const planning::Footpoint g = planning::DirectedProjector(cloud, d).project(start);
  const auto hit = surface.intersect(start, d);
  if (!hit) throw std::logic_error("fig5: the ray misses the surface");

  std::ofstream pts(out / ("fig5" + tag + "_points.csv"));
  pts.precision(9);
  pts << "cloud_index,x,y,z,cut,removed_after\n";
  for (const auto& p : trace.points) {
    const Eigen::Vector3d& x = cloud.points[static_cast<std::size_t>(p.cloud_index)];
    pts << p.cloud_index << ',' << x.x() << ',' << x.y() << ',' << x.z() << ',' << cut_name(p.cut) << ','
        << p.removed_after << '\n';
  }
  std::ofstream its(out / ("fig5" + tag + "_iterations.csv"));
  its.precision(9);
  its << "j,test_x,test_y,test_z,proj_x,proj_y,proj_z,working_points,alpha_mean,alpha_max,alpha_lim,distance_limit_m,"
         "epsilon_m,last\n";
  for (std::size_t j = 0; j < trace.iterations.size(); ++j) {
    const auto& it = trace.iterations[j];
    its << j + 1 << ',' << it.p_W_test.x() << ',' << it.p_W_test.y() << ',' << it.p_W_test.z() << ','
        << it.p_W_proj.x() << ',' << it.p_W_proj.y() << ',' << it.p_W_proj.z() << ',' << it.working_points << ','
        << it.alpha_mean << ',' << it.alpha_max << ',' << it.alpha_lim << ',' << it.distance_limit_m << ','
        << it.epsilon_m << ',' << (it.last ? 1 : 0) << '\n';
  }
  std::ofstream sum(out / ("fig5" + tag + "_summary.csv"));
  sum.precision(9);
  sum << "start_x,start_y,start_z,dir_x,dir_y,dir_z,cylinder_radius_m,noise_m,spacing_m,true_t,dp_status,dp_t,"
         "dp_iterations,dp_points_used,fit_status,fit_t\n";
  sum << start.x() << ',' << start.y() << ',' << start.z() << ',' << d.x() << ',' << d.y() << ',' << d.z() << ','
      << trace.cylinder_radius_m << ',' << dp.scale().noise_m << ',' << dp.scale().median_spacing_m << ',' << hit->t
      << ',' << planning::to_string(f.status) << ',' << f.ray_parameter << ',' << f.iterations << ','
      << f.points_used << ',' << planning::to_string(g.status) << ',' << g.ray_parameter << '\n';
  std::printf("fig5%s: rho %.1f mm, %zu cylinder points, %zu iterations, dp %s error %.3f mm, fit %s error %.3f mm\n",
              tag.c_str(), trace.cylinder_radius_m * 1e3, trace.points.size(), trace.iterations.size(),
              std::string(planning::to_string(f.status)).c_str(), (f.ray_parameter - hit->t) * 1e3,
              std::string(planning::to_string(g.status)).c_str(), (g.ray_parameter - hit->t) * 1e3);
}

// The same ray twice: with the default cylinder (4 spacings), and with one of 2 cm, which holds
// enough points for eq. (6) to cut several times before the set reaches min_points.
int fig5(const fs::path& out, bool quick) {
  const auto surface = testing::make_full_cylinder(0.15, 0.8);
  testing::CloudOptions o;
  o.points = quick ? 20000 : 100000;
  o.noise_sigma_m = 1e-3;
  o.seed = 7;
  const geometry::PointCloud cloud = testing::sample_cloud(*surface, o);
  io::write_point_cloud_ply(out / "fig5_cloud.ply", cloud);
  // Off the crest, where the front face slopes (≈ 24°) and the back face lies behind it.
  const Eigen::Vector3d start = surface->view_origin() + Eigen::Vector3d(0.06, 0.05, 0);
  trace_one(out, "", cloud, *surface, start, 0.0);
  trace_one(out, "_wide", cloud, *surface, start, 0.02);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3 || (std::strcmp(argv[1], "fig4") != 0 && std::strcmp(argv[1], "fig5") != 0)) {
    std::fprintf(stderr, "usage: %s fig4|fig5 OUTDIR [--quick]\n", argv[0]);
    return 2;
  }
  const bool quick = argc > 3 && std::strcmp(argv[3], "--quick") == 0;
  try {
    const fs::path out = argv[2];
    fs::create_directories(out);
    return std::strcmp(argv[1], "fig4") == 0 ? fig4(out, quick) : fig5(out, quick);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "paper_projection: %s\n", e.what());
    return 1;
  }
}
