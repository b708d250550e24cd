#include "projection_metrics.hpp"

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <numbers>

namespace vbic::testing {

ProjectionMetrics measure_projection(const Surface& surface, const geometry::PointCloud& cloud,
                                     const planning::ProjectionParams& params, const RayGrid& grid) {
  using clock = std::chrono::steady_clock;
  const Eigen::Vector3d d = surface.view_direction().normalized();
  const Eigen::Vector3d o = surface.view_origin();
  // Any basis of the curve plane will do for a grid.
  const Eigen::Vector3d e1 = d.unitOrthogonal();
  const Eigen::Vector3d e2 = d.cross(e1);
  const double extent = grid.extent_m > 0 ? grid.extent_m : surface.safe_radius();

  std::vector<Eigen::Vector3d> starts;
  for (int i = 0; i < grid.per_side; ++i) {
    for (int j = 0; j < grid.per_side; ++j) {
      const double x = -extent + 2 * extent * i / (grid.per_side - 1);
      const double y = -extent + 2 * extent * j / (grid.per_side - 1);
      starts.push_back(o + x * e1 + y * e2);
    }
  }
  if (grid.include_misses) {
    const geometry::Bounds3 b = surface.bounds();
    const double far = 0.5 * b.diagonal() + 0.05;
    for (int k = 0; k < 24; ++k) {
      const double a = 2 * std::numbers::pi * k / 24;
      starts.push_back(o + far * (std::cos(a) * e1 + std::sin(a) * e2));
    }
  }

  ProjectionMetrics m;
  const auto t0 = clock::now();
  const planning::DirectedProjector projector(cloud, d, params);
  const auto t1 = clock::now();
  const std::vector<planning::Footpoint> fps = projector.project(starts);
  const auto t2 = clock::now();
  m.build_seconds = std::chrono::duration<double>(t1 - t0).count();
  m.scale = projector.scale();
  m.seconds_per_footpoint = std::chrono::duration<double>(t2 - t1).count() / static_cast<double>(starts.size());

  double sum_sq = 0, sum_angle = 0, sum_sigma = 0, sum_angle_sq = 0;
  int n_err = 0, n_sigma = 0;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const auto hit = surface.intersect(starts[k], d);
    const planning::Footpoint& fp = fps[k];
    if (!hit) {
      ++m.missing_rays;
      if (fp.ok()) ++m.missing_ok;
      continue;
    }
    const double incidence = std::acos(std::min(1.0, std::abs(hit->normal.dot(d)))) * 180 / std::numbers::pi;
    if (incidence > 75) continue;
    ++m.hitting_rays;
    ++m.status_counts[std::string(planning::to_string(fp.status))];
    m.mean_iterations += fp.iterations;
    if (!fp.ok()) continue;
    ++m.hitting_ok;
    const double err = fp.ray_parameter - hit->t;
    const auto next = surface.intersect(starts[k] + (hit->t + 1e-9) * d, d);
    if (next && err > 0.5 * next->t) ++m.back_side;
    sum_sq += err * err;
    m.max_along_ray_m = std::max(m.max_along_ray_m, std::abs(err));
    const double angle = std::acos(std::clamp(fp.n_WF.dot(hit->normal), -1.0, 1.0)) * 180 / std::numbers::pi;
    sum_angle += angle;
    sum_angle_sq += angle * angle;
    if (std::isfinite(fp.normal_sigma_rad)) {
      sum_sigma += fp.normal_sigma_rad * 180 / std::numbers::pi;
      ++n_sigma;
    }
    m.normal_max_deg = std::max(m.normal_max_deg, angle);
    ++n_err;
  }
  if (m.hitting_rays > 0) m.mean_iterations /= m.hitting_rays;
  if (n_err > 0) {
    m.rms_along_ray_m = std::sqrt(sum_sq / n_err);
    m.normal_mean_deg = sum_angle / n_err;
    m.normal_err_axis_rms_deg = std::sqrt(sum_angle_sq / (2.0 * n_err));  // two tangent axes
  }
  if (n_sigma > 0) {
    m.normal_sigma_mean_deg = sum_sigma / n_sigma;
  }
  return m;
}

}  // namespace vbic::testing
