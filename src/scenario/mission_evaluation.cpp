// Clouds and footpoints against the true target.
#include "vbic/scenario/mission_evaluation.hpp"

#include <algorithm>
#include <numbers>

namespace vbic::scenario {

CloudAccuracy evaluate_cloud(std::span<const Eigen::Vector3d> p_W, const MeshGroundTruth& truth) {
  CloudAccuracy out;
  out.points = p_W.size();
  if (p_W.empty()) return out;
  std::vector<double> errors;
  errors.reserve(p_W.size());
  for (const Eigen::Vector3d& p : p_W) errors.push_back(truth.closest(p).distance_m);
  out.within_1cm = static_cast<double>(std::count_if(errors.begin(), errors.end(), [](double e) { return e <= 0.01; })) /
                   static_cast<double>(errors.size());
  std::nth_element(errors.begin(), errors.begin() + static_cast<long>(errors.size() / 2), errors.end());
  out.median_m = errors[errors.size() / 2];
  return out;
}

FootpointAccuracy evaluate_footpoints(const std::vector<planning::Footpoint>& footpoints, const MeshGroundTruth& truth) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  FootpointAccuracy out;
  double sum_sq = 0, sum_angle = 0;
  for (const planning::Footpoint& f : footpoints) {
    if (f.status != planning::FootpointStatus::ok) continue;
    const ClosestPoint c = truth.closest(f.p_WF);
    sum_sq += c.distance_m * c.distance_m;
    sum_angle += std::acos(std::clamp(f.n_WF.dot(c.n_W), -1.0, 1.0)) / kDeg;
    ++out.ok;
  }
  if (out.ok > 0) {
    out.rmse_m = std::sqrt(sum_sq / out.ok);
    out.normal_mean_err_deg = sum_angle / out.ok;
  }
  return out;
}

}  // namespace vbic::scenario
