// Loop closing: detection at a new keyframe and the correction of a loop found (its pose
// graph: pose_graph.cpp, point fusion: point_fusion.cpp).
#include "loop_closer.hpp"
#include "pose_search.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>

namespace vbic::perception::detail {

void LoopCloser::detect_and_close(Map& map, int k, const Relocaliser& places) {
  last_closed_ = false;
  last_ms_ = 0.0;
  // Not within a local window of the last closure: the same loop seen again from the next
  // keyframes (their old neighbours are not all covisible with the recent side yet).
  if (!params_.loop_closure || k <= params_.local_window ||
      (last_loop_keyframe_ >= 0 && k - last_loop_keyframe_ <= params_.local_window)) {
    return;
  }
  const auto start = std::chrono::steady_clock::now();
  const Keyframe& kf = map.keyframe(k);
  // The recent side: the local window's predecessors and every keyframe covisible with them.
  std::vector<char> recent(static_cast<std::size_t>(map.keyframe_count()), 0);
  for (int i = std::max(0, k - params_.local_window); i < k; ++i) {
    if (map.keyframe(i).bad) continue;
    recent[static_cast<std::size_t>(i)] = 1;
    for (const auto& [c, n] : map.covisible_keyframes(i, params_.covisible_min_points)) recent[static_cast<std::size_t>(c)] = 1;
  }
  recent[static_cast<std::size_t>(k)] = 1;
  const std::map<int, int> covisible = map.covisible_keyframes(k, params_.covisible_min_points);
  // A loop found by tracking itself: it projects every map point, so when the drift is within
  // its search window the new keyframe already shares points with an old keyframe that nothing
  // on the recent side sees. Otherwise, place recognition: old keyframes scoring at least as well
  // as the least similar covisible keyframe.
  std::vector<int> candidates;
  int best_shared = 0;
  for (const auto& [c, n] : covisible) {
    if (!recent[static_cast<std::size_t>(c)] && n > best_shared) best_shared = n, candidates = {c};
  }
  const bool tracked = !candidates.empty();
  if (!tracked && !places.vocabulary().empty()) {
    double min_score = std::numeric_limits<double>::infinity();
    for (const auto& [c, n] : covisible) {
      min_score = std::min(min_score, bow_score(kf.bow, map.keyframe(c).bow));
    }
    std::vector<char> excluded = recent;
    for (const auto& [c, n] : covisible) excluded[static_cast<std::size_t>(c)] = 1;
    if (std::isfinite(min_score)) candidates = places.place_candidates(map, kf.bow, excluded, min_score, params_.loop_candidates);
  }
  for (const int c : candidates) {
    // The old place's points only (the candidate's and its covisible keyframes' off the recent
    // side): the pose of keyframe k in the old map, against the drifted one it has now.
    std::vector<char> mask(static_cast<std::size_t>(map.point_count()), 0);
    std::vector<int> group{c};
    for (const auto& [g, n] : map.covisible_keyframes(c, params_.covisible_min_points)) {
      if (!recent[static_cast<std::size_t>(g)]) group.push_back(g);
    }
    for (const int g : group) {
      for (const int p : map.keyframe(g).point_of_feature) {
        if (p >= 0) mask[static_cast<std::size_t>(p)] = 1;
      }
    }
    const Frame& frame = kf.frame;
    geometry::Posed X_MK_loop = kf.X_MC;
    int inliers = 0;
    if (tracked) {
      std::vector<int> pof = search_by_projection(map, calib_, params_, frame, X_MK_loop, params_.lost_search_radius_px, &mask, nullptr);
      inliers = optimize_pose(map, calib_, params_, frame, X_MK_loop, pof);
    } else {
      std::vector<int> pof;
      inliers = places.pose_from_keyframe(map, frame, kf.feature_words, c, &mask, nullptr, X_MK_loop, pof);
    }
    if (inliers < params_.loop_min_inliers) continue;
    // When tracking re-found the old place itself, its frames already observe the old points:
    // the loop is tied in the data. Fusing the remaining duplicates on top was measured to make
    // the final map worse there (pipe orbit: ATE 1.2 -> 2.1 mm, the middle of the loop 2 -> 4 mm),
    // so only the poses are corrected; after a real gap (place recognition) they are fused.
    correct_loop(map, c, k, X_MK_loop, !tracked);
    ++loop_closures_;
    last_loop_keyframe_ = k;
    last_closed_ = true;
    break;
  }
  last_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void LoopCloser::correct_loop(Map& map, int old_kf, int k, const geometry::Posed& X_MK_loop, bool fuse) const {
  if (!correct_loop_poses(map, params_, old_kf, k, X_MK_loop) || !fuse) return;
  // Duplicates: the old place's points projected into the new keyframe and its covisible ones.
  std::vector<int> old_points;
  std::set<int> old_group{old_kf};
  for (const auto& [g, s] : map.covisible_keyframes(old_kf, params_.covisible_min_points)) old_group.insert(g);
  std::set<int> seen;
  for (const int g : old_group) {
    for (const int p : map.keyframe(g).point_of_feature) {
      if (p >= 0 && !map.point(p).bad && seen.insert(p).second) old_points.push_back(p);
    }
  }
  std::vector<int> targets{k};
  for (const auto& [g, s] : map.covisible_keyframes(k, params_.covisible_min_points)) {
    if (!old_group.count(g)) targets.push_back(g);
  }
  for (const int t : targets) (void)fuse_points(map, calib_, params_, t, old_points);
}

}  // namespace vbic::perception::detail
