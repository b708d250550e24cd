// Local mapping: keyframe decisions and insertion, new points from stereo depth, local (in the
// background or not) and global bundle adjustment.
#include "local_mapper.hpp"

#include <algorithm>
#include <chrono>

namespace vbic::perception::detail {

bool LocalMapper::need_keyframe(const Map& map, const Frame& frame, const std::vector<int>& point_of_feature) const {
  // After ORB-SLAM2's Tracking::NeedNewKeyFrame (stereo / RGB-D), with a reference count that
  // means the same for both sensors: of the reference keyframe's points, those tracking has
  // found again in some later frame (`found` > 1), and of those, how many this frame tracks. The
  // old count, every point of the keyframe against every inlier, asked an RGB-D frame to track
  // 75 % of ~1200 points made from its depth, while ORB re-detects only 60–80 % of a view's
  // corners in the next frame (a different 1200 each time; stereo points, corners found in both
  // images, repeat better): a keyframe every 1–3 frames, 103–135 of 160 on a fast scan.
  const int r = map.keyframe_count() - 1;
  const Keyframe& ref = map.keyframe(r);
  int ref_points = 0;
  for (const int p : ref.point_of_feature) {
    if (p >= 0 && !map.point(p).bad && map.point(p).found > 1) ++ref_points;
  }
  int ref_tracked = 0, tracked_close = 0, untracked_close = 0;
  for (std::size_t f = 0; f < frame.features.size(); ++f) {
    const int q = point_of_feature[f];
    if (q >= 0) {
      const auto& obs = map.point(q).observations;
      ref_tracked += std::any_of(obs.begin(), obs.end(), [r](const std::pair<int, int>& o) { return o.first == r; }) ? 1 : 0;
    }
    if (frame.features[f].has_stereo()) (q >= 0 ? tracked_close : untracked_close) += 1;
  }
  // Few close points tracked while many new ones could be made (ORB-SLAM2's rule for stereo).
  const bool need_close = tracked_close < 100 && untracked_close > 70;
  // The view has changed enough: a share of the reference's points is no longer tracked.
  const bool changed = ref_tracked < params_.keyframe_track_ratio * ref_points || need_close;
  // Tracking is weak: insert now, even while the local BA runs (it is then waited for).
  const bool weak = ref_tracked < params_.keyframe_weak_ratio * ref_points || need_close;
  // Local mapping is idle when no background BA is pending (decided at fixed frames: deterministic).
  const bool idle = !pending_job_;
  const bool due = frames_since_keyframe_ >= params_.max_frames_between_keyframes;
  return changed && (idle || weak || due);
}

int LocalMapper::insert_keyframe(Map& map, const Frame& frame, int frame_index, const geometry::Posed& X_MC,
                                 const std::vector<int>& point_of_feature) {
  const int k = map.add_keyframe(frame_index, X_MC, frame, point_of_feature);
  for (int f = 0; f < static_cast<int>(frame.features.size()); ++f) {
    const Feature& feature = frame.features[static_cast<std::size_t>(f)];
    const int p = point_of_feature[static_cast<std::size_t>(f)];
    if (p >= 0) {
      map.add_observation(p, k, f);
      map.set_descriptor(p, feature.descriptor);
    } else if (feature.has_stereo()) {
      (void)map.add_point(X_MC * calib_.intrinsics.unproject(feature.uv.x(), feature.uv.y(), feature.depth_m), k, f);
    }
  }
  frames_since_keyframe_ = 0;
  return k;
}

void LocalMapper::adjust_new_keyframe(Map& map, int frame_index) {
  if (params_.local_ba_delay_frames == 0) {
    (void)bundle_adjust(map, local_window(map), params_.local_ba_iterations);
    cull_points(map);
    cull_keyframes(map);
    return;
  }
  // In the background, on a snapshot: applied by finish_pending_ba() at a fixed later frame.
  auto job = std::make_unique<BaJob>();
  if (!BaJob::make(map, calib_, params_.ba, local_window(map), params_.local_ba_iterations, *job)) {
    cull_points(map);
    cull_keyframes(map);
    return;
  }
  BaJob* raw = job.get();
  pending_job_ = std::move(job);
  pending_apply_frame_ = frame_index + params_.local_ba_delay_frames;
  pending_worker_ = std::async(params_.background_ba ? std::launch::async : std::launch::deferred, [raw] { raw->run(); });
}

std::vector<int> LocalMapper::local_window(const Map& map) const {
  // The newest `local_window` keyframes that were not culled, oldest first (never keyframe 0).
  std::vector<int> window;
  for (int i = map.keyframe_count() - 1; i >= 1 && static_cast<int>(window.size()) < params_.local_window; --i) {
    if (!map.keyframe(i).bad) window.push_back(i);
  }
  std::reverse(window.begin(), window.end());
  return window;
}

double LocalMapper::finish_pending_ba(Map& map) {
  last_ba_applied_ = false;
  if (!pending_job_) return 0.0;
  const auto start = std::chrono::steady_clock::now();
  pending_worker_.get();  // rethrows what the worker threw
  const double wait_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  const std::unique_ptr<BaJob> job = std::move(pending_job_);
  pending_apply_frame_ = -1;
  (void)job->apply(map);
  cull_points(map);
  cull_keyframes(map);
  last_ba_ms_ = 1e3 * job->seconds;
  last_ba_applied_ = true;
  return wait_ms;
}

BaStatus LocalMapper::bundle_adjust(Map& map, const std::vector<int>& free_keyframes, int iterations) const {
  std::vector<int> free = free_keyframes;
  if (free.empty()) {
    for (int i = 1; i < map.keyframe_count(); ++i) {
      if (!map.keyframe(i).bad) free.push_back(i);
    }
  }
  if (free.empty()) return BaStatus::converged;
  BaJob job;
  if (!BaJob::make(map, calib_, params_.ba, free, iterations, job)) return BaStatus::converged;
  job.run();
  return job.apply(map);
}

}  // namespace vbic::perception::detail
