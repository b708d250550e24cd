// Mapping steps of FeatureMapper: the first keyframe, keyframe decisions and insertion, new points
// from stereo depth, local and global bundle adjustment, point culling.
#include "mapper_state.hpp"

#include <algorithm>
#include <map>
#include <set>

namespace vbic::perception {

namespace {

double feature_sigma(const Frame& frame, const Feature& f) {
  return frame.level_scale.empty() ? 1.0 : frame.level_scale[static_cast<std::size_t>(f.octave)];
}

}  // namespace

void FeatureMapper::State::update_view_direction(int point) {
  MapPointData& mp = points[static_cast<std::size_t>(point)];
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& [kf, f] : mp.observations) {
    sum += (mp.p_W - keyframes[static_cast<std::size_t>(kf)].X_WC.translation()).normalized();
  }
  if (sum.norm() > 0.0) mp.view_direction_W = sum.normalized();
}

void FeatureMapper::State::mark_bad(int point) {
  MapPointData& mp = points[static_cast<std::size_t>(point)];
  for (const auto& [kf, f] : mp.observations) {
    keyframes[static_cast<std::size_t>(kf)].point_of_feature[static_cast<std::size_t>(f)] = -1;
  }
  mp.observations.clear();
  mp.bad = true;
}

void FeatureMapper::State::initialize(const Frame& frame, int frame_index) {
  insert_keyframe(frame, frame_index, geometry::Posed::Identity(), std::vector<int>(frame.features.size(), -1));
}

bool FeatureMapper::State::need_keyframe(const Frame& frame, const std::vector<int>& point_of_feature,
                                         int inliers) const {
  const KeyframeData& ref = keyframes.back();
  int ref_points = 0;
  for (const int p : ref.point_of_feature) ref_points += (p >= 0 && !points[static_cast<std::size_t>(p)].bad) ? 1 : 0;
  int tracked_close = 0, untracked_close = 0;
  for (std::size_t f = 0; f < frame.features.size(); ++f) {
    if (!frame.features[f].has_stereo()) continue;
    (point_of_feature[f] >= 0 ? tracked_close : untracked_close) += 1;
  }
  // ORB-SLAM2's stereo rule: few close points tracked while many new ones could be made.
  const bool need_close = tracked_close < 100 && untracked_close > 70;
  return inliers < params.keyframe_track_ratio * ref_points || need_close ||
         frames_since_keyframe >= params.max_frames_between_keyframes;
}

void FeatureMapper::State::insert_keyframe(const Frame& frame, int frame_index, const geometry::Posed& X_WC,
                                           const std::vector<int>& point_of_feature) {
  const int k = static_cast<int>(keyframes.size());
  keyframes.push_back({frame_index, X_WC, frame, point_of_feature});
  KeyframeData& kf = keyframes.back();
  for (int f = 0; f < static_cast<int>(frame.features.size()); ++f) {
    const Feature& feature = frame.features[static_cast<std::size_t>(f)];
    int& p = kf.point_of_feature[static_cast<std::size_t>(f)];
    if (p >= 0) {
      MapPointData& mp = points[static_cast<std::size_t>(p)];
      mp.observations.emplace_back(k, f);
      mp.descriptor = feature.descriptor;
      update_view_direction(p);
    } else if (feature.has_stereo()) {
      MapPointData mp;
      mp.p_W = X_WC * calib.intrinsics.unproject(feature.uv.x(), feature.uv.y(), feature.depth_m);
      mp.descriptor = feature.descriptor;
      mp.observations.emplace_back(k, f);
      mp.view_direction_W = (mp.p_W - X_WC.translation()).normalized();
      mp.first_keyframe = k;
      p = static_cast<int>(points.size());
      points.push_back(mp);
    }
  }
  frames_since_keyframe = 0;
  if (k > 0) {
    std::vector<int> window;
    for (int i = std::max(1, k - params.local_window + 1); i <= k; ++i) window.push_back(i);
    (void)bundle_adjust(window, params.local_ba_iterations);
    cull_points();
  }
}

BaStatus FeatureMapper::State::bundle_adjust(const std::vector<int>& free_keyframes, int iterations) {
  std::vector<int> free = free_keyframes;
  if (free.empty()) {
    for (int i = 1; i < static_cast<int>(keyframes.size()); ++i) free.push_back(i);
  }
  if (free.empty()) return BaStatus::converged;
  const std::set<int> free_set(free.begin(), free.end());
  // The points seen by the free keyframes, and every keyframe that sees them (fixed if not free).
  std::set<int> point_set;
  for (const int k : free) {
    for (const int p : keyframes[static_cast<std::size_t>(k)].point_of_feature) {
      if (p >= 0 && !points[static_cast<std::size_t>(p)].bad) point_set.insert(p);
    }
  }
  BaProblem problem;
  problem.calib = calib;
  std::map<int, int> camera_of_keyframe, index_of_point;
  std::vector<int> keyframe_of_camera, point_of_index;
  std::vector<std::pair<int, int>> source;  // (point, observation index in the point) per BA observation
  for (const int p : point_set) {
    index_of_point[p] = static_cast<int>(problem.points.size());
    point_of_index.push_back(p);
    problem.points.push_back({points[static_cast<std::size_t>(p)].p_W, false});
    const MapPointData& mp = points[static_cast<std::size_t>(p)];
    for (std::size_t o = 0; o < mp.observations.size(); ++o) {
      const auto [k, f] = mp.observations[o];
      if (!camera_of_keyframe.count(k)) {
        camera_of_keyframe[k] = static_cast<int>(problem.cameras.size());
        keyframe_of_camera.push_back(k);
        // Keyframe 0 defines the map frame: always fixed (the gauge).
        problem.cameras.push_back({keyframes[static_cast<std::size_t>(k)].X_WC, k == 0 || !free_set.count(k)});
      }
      const KeyframeData& kf = keyframes[static_cast<std::size_t>(k)];
      const Feature& feature = kf.frame.features[static_cast<std::size_t>(f)];
      BaObservation obs;
      obs.camera = camera_of_keyframe[k];
      obs.point = index_of_point[p];
      obs.uv = feature.uv;
      obs.u_right = feature.has_stereo() ? feature.u_right : -1.0;
      obs.sigma_px = feature_sigma(kf.frame, feature);
      problem.observations.push_back(obs);
      source.emplace_back(p, static_cast<int>(o));
    }
  }
  bool any_fixed = false;
  for (const BaCamera& c : problem.cameras) any_fixed |= c.fixed;
  if (!any_fixed || problem.observations.empty()) return BaStatus::converged;

  // Two passes as ORB-SLAM2: a first solve with the Huber kernel, then outliers out and again.
  BaOptions options = params.ba;
  options.max_iterations = std::max(1, iterations / 2);
  BaResult result = solve_bundle_adjustment(problem, options);
  if (result.status == BaStatus::failed) return result.status;
  for (std::size_t i = 0; i < problem.observations.size(); ++i) {
    problem.observations[i].enabled = result.chi2[i] <= outlier_chi2(problem.observations[i]);
  }
  options.max_iterations = std::max(1, iterations - iterations / 2);
  result = solve_bundle_adjustment(problem, options);
  if (result.status == BaStatus::failed) return result.status;

  for (std::size_t c = 0; c < problem.cameras.size(); ++c) {
    keyframes[static_cast<std::size_t>(keyframe_of_camera[c])].X_WC = problem.cameras[c].X_WC;
  }
  for (std::size_t i = 0; i < problem.points.size(); ++i) {
    points[static_cast<std::size_t>(point_of_index[i])].p_W = problem.points[i].p_W;
  }
  // Remove outlier observations (from the back, so observation indices stay valid).
  for (std::size_t i = problem.observations.size(); i-- > 0;) {
    if (result.chi2[i] <= outlier_chi2(problem.observations[i])) continue;
    const auto [p, o] = source[i];
    MapPointData& mp = points[static_cast<std::size_t>(p)];
    const auto [k, f] = mp.observations[static_cast<std::size_t>(o)];
    keyframes[static_cast<std::size_t>(k)].point_of_feature[static_cast<std::size_t>(f)] = -1;
    mp.observations.erase(mp.observations.begin() + o);
  }
  for (const int p : point_set) {
    if (points[static_cast<std::size_t>(p)].observations.empty()) {
      mark_bad(p);
    } else {
      update_view_direction(p);
    }
  }
  return result.status;
}

void FeatureMapper::State::cull_points() {
  const int k = static_cast<int>(keyframes.size()) - 1;
  for (int p = 0; p < static_cast<int>(points.size()); ++p) {
    MapPointData& mp = points[static_cast<std::size_t>(p)];
    if (mp.bad) continue;
    // Found in under a quarter of the frames that should have seen it: a bad match or a point
    // on a silhouette. Not re-observed in any other keyframe two keyframes on: unreliable.
    const bool rarely_found = mp.visible >= 8 && mp.found < 0.25 * mp.visible;
    const bool unconfirmed = k - mp.first_keyframe >= 2 && mp.observations.size() < 2;
    if (rarely_found || unconfirmed) mark_bad(p);
  }
}

}  // namespace vbic::perception
