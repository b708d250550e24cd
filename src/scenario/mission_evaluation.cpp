// Clouds and footpoints against the true target.
#include "vbic/scenario/mission_evaluation.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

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

RelativePoseError relative_pose_error(std::span<const double> t_s, std::span<const geometry::Posed> X_true,
                                      std::span<const geometry::Posed> X_estimated, double delta_s) {
  if (t_s.size() != X_true.size() || t_s.size() != X_estimated.size()) {
    throw std::invalid_argument("relative_pose_error: " + std::to_string(t_s.size()) + " times, " + std::to_string(X_true.size()) +
                                " true and " + std::to_string(X_estimated.size()) + " estimated poses; expected one of each per time");
  }
  if (!(std::isfinite(delta_s) && delta_s > 0)) throw std::invalid_argument("relative_pose_error: delta_s must be finite and > 0");
  for (std::size_t k = 0; k < t_s.size(); ++k) {
    if (!std::isfinite(t_s[k]) || (k > 0 && t_s[k] < t_s[k - 1])) {
      throw std::invalid_argument("relative_pose_error: time " + std::to_string(k) + " is not finite or goes back");
    }
  }
  RelativePoseError out;
  double translation_sq = 0, rotation_sq = 0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < t_s.size(); ++i) {
    j = std::max(j, i + 1);
    // A microsecond of slack: 0.1 k seconds apart by ten frames is 0.9999999999999999 s in doubles.
    while (j < t_s.size() && t_s[j] - t_s[i] < delta_s - 1e-6) ++j;
    if (j >= t_s.size()) break;
    const geometry::Posed E = geometry::inverse(geometry::inverse(X_true[i]) * X_true[j]) * (geometry::inverse(X_estimated[i]) * X_estimated[j]);
    translation_sq += E.translation().squaredNorm();
    rotation_sq += std::pow(Eigen::AngleAxisd(E.linear()).angle() * 180.0 / std::numbers::pi, 2);
    ++out.pairs;
  }
  if (out.pairs > 0) {
    out.translation_rmse_m = std::sqrt(translation_sq / out.pairs);
    out.rotation_rmse_deg = std::sqrt(rotation_sq / out.pairs);
  }
  return out;
}

}  // namespace vbic::scenario
