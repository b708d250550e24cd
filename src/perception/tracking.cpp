// Tracking steps of FeatureMapper: search by projection and motion-only bundle adjustment.
#include "mapper_state.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vbic::perception {

FeatureGrid::FeatureGrid(const Frame& frame, int width, int height)
    : cols_((width + kCell - 1) / kCell), rows_((height + kCell - 1) / kCell), frame_(&frame) {
  cells_.resize(static_cast<std::size_t>(cols_ * rows_));
  for (int i = 0; i < static_cast<int>(frame.features.size()); ++i) {
    const Eigen::Vector2d& uv = frame.features[static_cast<std::size_t>(i)].uv;
    const int cx = std::clamp(static_cast<int>(std::floor(uv.x() / kCell)), 0, cols_ - 1);
    const int cy = std::clamp(static_cast<int>(std::floor(uv.y() / kCell)), 0, rows_ - 1);
    cells_[static_cast<std::size_t>(cy * cols_ + cx)].push_back(i);
  }
}

void FeatureGrid::query(double u, double v, double radius, std::vector<int>& out) const {
  out.clear();
  const int x0 = std::max(0, static_cast<int>(std::floor((u - radius) / kCell)));
  const int x1 = std::min(cols_ - 1, static_cast<int>(std::floor((u + radius) / kCell)));
  const int y0 = std::max(0, static_cast<int>(std::floor((v - radius) / kCell)));
  const int y1 = std::min(rows_ - 1, static_cast<int>(std::floor((v + radius) / kCell)));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      for (const int i : cells_[static_cast<std::size_t>(y * cols_ + x)]) {
        const Eigen::Vector2d& uv = frame_->features[static_cast<std::size_t>(i)].uv;
        if (std::abs(uv.x() - u) <= radius && std::abs(uv.y() - v) <= radius) out.push_back(i);
      }
    }
  }
}

geometry::Posed FeatureMapper::State::last_good_pose() const {
  for (auto it = records.rbegin(); it != records.rend(); ++it) {
    if (it->status == TrackingStatus::ok) {
      return keyframes[static_cast<std::size_t>(it->reference_keyframe)].X_WC * it->X_KC;
    }
  }
  return geometry::Posed::Identity();
}

std::vector<int> FeatureMapper::State::search_by_projection(const Frame& frame, const geometry::Posed& X_WC,
                                                            double radius) {
  const geometry::PinholeIntrinsics& K = calib.intrinsics;
  const geometry::Posed X_CW = X_WC.inverse();
  const Eigen::Vector3d p_WC = X_WC.translation();
  const FeatureGrid grid(frame, K.width, K.height);
  std::vector<int> point_of_feature(frame.features.size(), -1);
  std::vector<int> distance_of_feature(frame.features.size(), std::numeric_limits<int>::max());
  std::vector<int> candidates;
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    MapPointData& mp = points[static_cast<std::size_t>(i)];
    if (mp.bad) continue;
    const Eigen::Vector3d p_C = X_CW * mp.p_W;
    if (p_C.z() < 0.05) continue;
    const Eigen::Vector2d px = K.project(p_C);
    if (!K.contains(px.x(), px.y())) continue;
    // Seen from more than 60° off its mean viewing direction, its descriptor no longer matches.
    if ((mp.p_W - p_WC).normalized().dot(mp.view_direction_W) < 0.5) continue;
    ++mp.visible;
    const double u_right = px.x() - calib.bf() / p_C.z();
    grid.query(px.x(), px.y(), radius, candidates);
    int best = std::numeric_limits<int>::max(), second = std::numeric_limits<int>::max(), best_f = -1;
    for (const int f : candidates) {
      const Feature& feature = frame.features[static_cast<std::size_t>(f)];
      if (feature.has_stereo() && std::abs(feature.u_right - u_right) > radius) continue;
      const int d = hamming_distance(feature.descriptor, mp.descriptor);
      if (d < best) {
        second = best, best = d, best_f = f;
      } else if (d < second) {
        second = d;
      }
    }
    if (best_f < 0 || best > params.max_descriptor_distance) continue;
    if (second != std::numeric_limits<int>::max() && best > params.ratio * second) continue;
    // One point per feature: the closer descriptor wins.
    if (best < distance_of_feature[static_cast<std::size_t>(best_f)]) {
      distance_of_feature[static_cast<std::size_t>(best_f)] = best;
      point_of_feature[static_cast<std::size_t>(best_f)] = i;
    }
  }
  return point_of_feature;
}

int FeatureMapper::State::optimize_pose(const Frame& frame, geometry::Posed& X_WC,
                                        std::vector<int>& point_of_feature) const {
  BaProblem problem;
  problem.calib = calib;
  problem.cameras.push_back({X_WC, false});
  std::vector<int> feature_of_obs;
  for (int f = 0; f < static_cast<int>(point_of_feature.size()); ++f) {
    const int p = point_of_feature[static_cast<std::size_t>(f)];
    if (p < 0) continue;
    const Feature& feature = frame.features[static_cast<std::size_t>(f)];
    problem.points.push_back({points[static_cast<std::size_t>(p)].p_W, true});
    BaObservation obs;
    obs.camera = 0;
    obs.point = static_cast<int>(problem.points.size()) - 1;
    obs.uv = feature.uv;
    obs.u_right = feature.has_stereo() ? feature.u_right : -1.0;
    obs.sigma_px = frame.level_scale.empty() ? 1.0 : frame.level_scale[static_cast<std::size_t>(feature.octave)];
    problem.observations.push_back(obs);
    feature_of_obs.push_back(f);
  }
  if (static_cast<int>(problem.observations.size()) < params.min_inliers) return 0;
  // ORB-SLAM2's scheme: optimise, reclassify every observation by χ² (outliers may come back
  // once the pose is better), optimise again without the outliers.
  BaOptions options = params.ba;
  options.max_iterations = 10;
  for (int round = 0; round < 3; ++round) {
    const BaResult result = solve_bundle_adjustment(problem, options);
    if (result.status == BaStatus::failed) return 0;
    for (std::size_t k = 0; k < problem.observations.size(); ++k) {
      problem.observations[k].enabled = result.chi2[k] <= outlier_chi2(problem.observations[k]);
    }
  }
  int inliers = 0;
  for (std::size_t k = 0; k < problem.observations.size(); ++k) {
    if (problem.observations[k].enabled) {
      ++inliers;
    } else {
      point_of_feature[static_cast<std::size_t>(feature_of_obs[k])] = -1;
    }
  }
  X_WC = problem.cameras[0].X_WC;
  return inliers;
}

}  // namespace vbic::perception
