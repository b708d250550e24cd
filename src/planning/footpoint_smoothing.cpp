#include "vbic/planning/footpoint_smoothing.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>
#include <string>

namespace vbic::planning {

std::vector<Footpoint> smooth_along_path(const std::vector<Eigen::Vector3d>& starts_W, const Eigen::Vector3d& direction_W,
                                         const std::vector<Footpoint>& footpoints, double sigma_m, bool closed) {
  if (starts_W.size() != footpoints.size()) {
    throw std::invalid_argument("smooth_along_path: " + std::to_string(starts_W.size()) + " starts for " +
                                std::to_string(footpoints.size()) + " footpoints");
  }
  if (!(std::isfinite(sigma_m) && sigma_m >= 0)) throw std::invalid_argument("smooth_along_path: sigma_m must be >= 0");
  // A norm that overflows (1e300) would normalise the direction to zero.
  if (!direction_W.allFinite() || direction_W.norm() < 1e-12 || !std::isfinite(direction_W.norm())) {
    throw std::invalid_argument("smooth_along_path: direction must be finite and non-zero, with a finite norm");
  }
  const std::size_t n = footpoints.size();
  for (std::size_t k = 0; k < n; ++k) {
    if (!starts_W[k].allFinite()) throw std::invalid_argument("smooth_along_path: start " + std::to_string(k) + " is not finite");
    // An ok footpoint's NaN would spread into every neighbour's fit.
    if (footpoints[k].ok() && (!footpoints[k].p_WF.allFinite() || !footpoints[k].n_WF.allFinite())) {
      throw std::invalid_argument("smooth_along_path: footpoint " + std::to_string(k) + " is ok but not finite");
    }
  }
  if (sigma_m == 0 || n < 3) return footpoints;
  const Eigen::Vector3d d = direction_W.normalized();
  // Arc length along the footpoints (ok ones; a failed sample keeps its ray start's place).
  std::vector<double> s(n, 0.0);
  std::vector<double> depth(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d here = footpoints[k].ok() ? footpoints[k].p_WF : starts_W[k];
    if (k > 0) {
      const Eigen::Vector3d before = footpoints[k - 1].ok() ? footpoints[k - 1].p_WF : starts_W[k - 1];
      s[k] = s[k - 1] + (here - before).norm();
    }
    if (footpoints[k].ok()) depth[k] = (footpoints[k].p_WF - starts_W[k]).dot(d);
  }
  const Eigen::Vector3d first = footpoints.front().ok() ? footpoints.front().p_WF : starts_W.front();
  const Eigen::Vector3d last = footpoints.back().ok() ? footpoints.back().p_WF : starts_W.back();
  const double period = s.back() + (last - first).norm();  // closed: the way back to the start
  if (!std::isfinite(period)) {
    throw std::invalid_argument("smooth_along_path: the path's arc length overflows (points beyond ~1e154 m)");
  }

  std::vector<Footpoint> out = footpoints;
  for (std::size_t k = 0; k < n; ++k) {
    if (!footpoints[k].ok()) continue;
    // Weighted linear fit of depth and normal against the signed arc-length offset u.
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Eigen::Matrix<double, 2, 4> B = Eigen::Matrix<double, 2, 4>::Zero();
    for (std::size_t j = 0; j < n; ++j) {
      if (!footpoints[j].ok()) continue;
      double u = s[j] - s[k];
      if (closed && period > 0) u -= period * std::round(u / period);
      if (std::abs(u) > 3.0 * sigma_m) continue;
      const double w = std::exp(-0.5 * u * u / (sigma_m * sigma_m));
      const Eigen::Vector2d basis(1.0, u);
      A += w * basis * basis.transpose();
      Eigen::Matrix<double, 1, 4> y;
      y << depth[j], footpoints[j].n_WF.transpose();
      B += w * basis * y;
    }
    if (std::abs(A.determinant()) < 1e-18 * (1.0 + A.squaredNorm())) continue;  // a lone sample: keep it
    const Eigen::Matrix<double, 1, 4> fit = A.ldlt().solve(B).row(0);  // the value at u = 0
    const Eigen::Vector3d normal = fit.tail<3>().transpose();
    if (normal.norm() < 1e-6) continue;
    out[k].p_WF = starts_W[k] + fit[0] * d;
    out[k].n_WF = normal.normalized();
    out[k].ray_parameter = footpoints[k].ray_parameter + (fit[0] - depth[k]);
  }
  return out;
}

}  // namespace vbic::planning
