#pragma once
// Private: local mapping. The keyframe decision, a keyframe's insertion (new points from its
// stereo depth), the local bundle adjustment of the newest keyframes — in track() or in a
// background thread on a snapshot, applied at a fixed later frame — the global one, and the
// culling of points and keyframes. It owns the background BA (job, worker, when to apply).

#include "ba_job.hpp"
#include "map.hpp"

#include "vbic/perception/feature_mapper.hpp"
#include "vbic/perception/stereo_calibration.hpp"

#include <future>
#include <memory>
#include <vector>

namespace vbic::perception::detail {

class LocalMapper {
 public:
  LocalMapper(const StereoCalibration& calib, const MapperParams& params) : calib_(calib), params_(params) {}

  // A frame was tracked (for MapperParams::max_frames_between_keyframes).
  void frame_tracked() { ++frames_since_keyframe_; }
  // The keyframe decision (MapperParams::keyframe_track_ratio): deterministic, as it depends on
  // frame indices only (a pending background BA), never on thread timing.
  [[nodiscard]] bool need_keyframe(const Map& map, const Frame& frame, const std::vector<int>& point_of_feature) const;
  // Adds `frame` as a keyframe at X_MC: it observes the points in `point_of_feature`, and its
  // other features with depth become new points. Returns its index.
  int insert_keyframe(Map& map, const Frame& frame, int frame_index, const geometry::Posed& X_MC,
                      const std::vector<int>& point_of_feature);
  // The local BA of the newest keyframe and the culling after it: now (local_ba_delay_frames
  // 0) or started in the background, to be applied at frame frame_index + delay.
  void adjust_new_keyframe(Map& map, int frame_index);

  [[nodiscard]] bool ba_pending() const { return pending_job_ != nullptr; }
  // A background BA is pending and frame `frame_index` is where it must be applied.
  [[nodiscard]] bool ba_due(int frame_index) const { return pending_job_ && frame_index >= pending_apply_frame_; }
  // A background local BA, if one runs: waits for it, applies it and culls. Returns the wait (ms).
  double finish_pending_ba(Map& map);
  // The worker time (ms) of the BA the last finish_pending_ba() applied, 0 if none.
  [[nodiscard]] double last_ba_ms() const { return last_ba_applied_ ? last_ba_ms_ : 0.0; }

  // BA over `free_keyframes` (and, if empty, all good ones but the first) in the calling
  // thread; returns the last solve's status.
  BaStatus bundle_adjust(Map& map, const std::vector<int>& free_keyframes, int iterations) const;

 private:
  // The local BA window of the newest keyframe.
  [[nodiscard]] std::vector<int> local_window(const Map& map) const;
  // Points rarely found where they should be seen, or not confirmed by a second keyframe.
  void cull_points(Map& map) const;
  // ORB-SLAM2's keyframe culling over the local window (never keyframe 0 or the newest).
  void cull_keyframes(Map& map) const;

  StereoCalibration calib_;
  MapperParams params_;
  int frames_since_keyframe_ = 0;
  // Background local BA (params.local_ba_delay_frames > 0): the job, the frame it must be
  // applied at, and the worker (declared after the job: destroyed first, it waits for the worker).
  std::unique_ptr<BaJob> pending_job_;
  int pending_apply_frame_ = -1;
  std::future<void> pending_worker_;
  double last_ba_ms_ = 0.0;  // worker time of the last applied background BA
  bool last_ba_applied_ = false;
};

}  // namespace vbic::perception::detail
