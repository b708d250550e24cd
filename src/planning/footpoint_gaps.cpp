#include "vbic/planning/footpoint_gaps.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace vbic::planning {
namespace {

void check_rays(const char* who, const std::vector<Eigen::Vector3d>& starts_W, const Eigen::Vector3d& direction_W,
                const std::vector<Footpoint>& footpoints) {
  const std::string name(who);
  if (starts_W.size() != footpoints.size()) {
    throw std::invalid_argument(name + ": " + std::to_string(starts_W.size()) + " ray starts for " +
                                std::to_string(footpoints.size()) + " footpoints");
  }
  // A norm that overflows (1e300) would normalise the direction to zero.
  if (!direction_W.allFinite() || direction_W.norm() == 0.0 || !std::isfinite(direction_W.norm())) {
    throw std::invalid_argument(name + ": the direction must be finite and non-zero, with a finite norm");
  }
  for (std::size_t k = 0; k < starts_W.size(); ++k) {
    if (!starts_W[k].allFinite()) throw std::invalid_argument(name + ": ray start " + std::to_string(k) + " is not finite");
    if (footpoints[k].ok() && (!footpoints[k].p_WF.allFinite() || !footpoints[k].n_WF.allFinite())) {
      throw std::invalid_argument(name + ": footpoint " + std::to_string(k) + " is ok but not finite");
    }
  }
}

double depth_along(const Footpoint& f, const Eigen::Vector3d& start, const Eigen::Vector3d& d) {
  return (f.p_WF - start).dot(d);
}

}  // namespace

int bridge_gaps(const std::vector<Eigen::Vector3d>& starts_W, const Eigen::Vector3d& direction_W,
                std::vector<Footpoint>& footpoints, double max_gap_m) {
  check_rays("bridge_gaps", starts_W, direction_W, footpoints);
  if (!(max_gap_m >= 0.0) || !std::isfinite(max_gap_m)) {
    throw std::invalid_argument("bridge_gaps: max_gap_m must be finite and >= 0, got " + std::to_string(max_gap_m));
  }
  if (max_gap_m == 0.0) return 0;
  const Eigen::Vector3d d = direction_W.normalized();
  const std::size_t n = footpoints.size();
  int filled = 0;
  for (std::size_t k = 1; k < n; ++k) {
    if (footpoints[k].ok() || !footpoints[k - 1].ok()) continue;  // k: the first of a run after an ok one
    std::size_t end = k;
    while (end < n && !footpoints[end].ok()) ++end;
    if (end == n) break;  // the run reaches the path's end
    const Footpoint a = footpoints[k - 1], b = footpoints[end];
    if ((b.p_WF - a.p_WF).norm() <= max_gap_m) {
      const double depth_a = depth_along(a, starts_W[k - 1], d), depth_b = depth_along(b, starts_W[end], d);
      for (std::size_t j = k; j < end; ++j) {
        const double w = double(j - (k - 1)) / double(end - (k - 1));
        Footpoint f;
        f.status = FootpointStatus::ok;
        f.ray_parameter = (1 - w) * depth_a + w * depth_b;
        f.p_WF = starts_W[j] + f.ray_parameter * d;
        f.n_WF = ((1 - w) * a.n_WF + w * b.n_WF).normalized();
        footpoints[j] = f;
        ++filled;
      }
    }
    k = end;
  }
  return filled;
}

std::vector<Eigen::Vector3d> hole_look_points(const std::vector<Eigen::Vector3d>& starts_W,
                                              const Eigen::Vector3d& direction_W,
                                              const std::vector<Footpoint>& footpoints, int max_runs) {
  check_rays("hole_look_points", starts_W, direction_W, footpoints);
  if (max_runs < 1) throw std::invalid_argument("hole_look_points: max_runs must be >= 1, got " + std::to_string(max_runs));
  const auto fixable = [&](std::size_t k) {
    const FootpointStatus s = footpoints[k].status;
    return s == FootpointStatus::miss || s == FootpointStatus::hole || s == FootpointStatus::edge;
  };
  const std::size_t n = footpoints.size();
  bool any_ok = false;
  for (std::size_t k = 0; k < n; ++k) {
    if (!footpoints[k].ok() && !fixable(k)) return {};
    any_ok |= footpoints[k].ok();
  }
  if (!any_ok) return {};
  const Eigen::Vector3d d = direction_W.normalized();
  std::vector<Eigen::Vector3d> points;
  for (std::size_t k = 0; k < n; ++k) {
    if (footpoints[k].ok() || (k > 0 && !footpoints[k - 1].ok())) continue;  // k: the first of a run
    std::size_t end = k;
    bool edge = false;
    for (; end < n && !footpoints[end].ok(); ++end) edge |= footpoints[end].status == FootpointStatus::edge;
    if (edge && (k == 0 || end == n)) return {};  // the surface ends there: an edge of the target
    double depth_sum = 0.0;
    int depths = 0;
    if (k > 0) {
      depth_sum += depth_along(footpoints[k - 1], starts_W[k - 1], d);
      ++depths;
    }
    if (end < n) {
      depth_sum += depth_along(footpoints[end], starts_W[end], d);
      ++depths;
    }
    if (depths > 0) points.push_back(starts_W[(k + end) / 2] + depth_sum / depths * d);
    k = end;
  }
  if (points.size() > static_cast<std::size_t>(max_runs)) return {};
  return points;
}

std::vector<Eigen::Vector3d> uncertain_look_points(const std::vector<Footpoint>& footpoints, double max_normal_sigma_rad,
                                                   int max_runs) {
  if (!(max_normal_sigma_rad > 0)) {
    throw std::invalid_argument("uncertain_look_points: max_normal_sigma_rad must be > 0, got " + std::to_string(max_normal_sigma_rad));
  }
  if (max_runs < 1) throw std::invalid_argument("uncertain_look_points: max_runs must be >= 1, got " + std::to_string(max_runs));
  const auto uncertain = [&](std::size_t k) { return footpoints[k].ok() && footpoints[k].normal_sigma_rad > max_normal_sigma_rad; };
  struct Run {
    std::size_t middle;
    double worst_sigma_rad;
  };
  std::vector<Run> runs;
  for (std::size_t k = 0; k < footpoints.size(); ++k) {
    if (!uncertain(k)) continue;
    std::size_t end = k;
    double worst = 0.0;
    for (; end < footpoints.size() && uncertain(end); ++end) worst = std::max(worst, footpoints[end].normal_sigma_rad);
    runs.push_back({(k + end - 1) / 2, worst});
    k = end;
  }
  std::stable_sort(runs.begin(), runs.end(), [](const Run& a, const Run& b) { return a.worst_sigma_rad > b.worst_sigma_rad; });
  if (runs.size() > static_cast<std::size_t>(max_runs)) runs.resize(static_cast<std::size_t>(max_runs));
  std::sort(runs.begin(), runs.end(), [](const Run& a, const Run& b) { return a.middle < b.middle; });
  std::vector<Eigen::Vector3d> points;
  for (const Run& r : runs) {
    if (footpoints[r.middle].p_WF.allFinite()) points.push_back(footpoints[r.middle].p_WF);
  }
  return points;
}

}  // namespace vbic::planning
