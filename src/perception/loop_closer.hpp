#pragma once
// Private: loop closing, at each new keyframe (before its local BA): detection by tracking
// itself or by place recognition outside the covisible keyframes, the loop's relative pose by
// PnP against the old place's points (metric: no scale to estimate, SE(3)), a pose graph over
// the keyframes with points moved with their first keyframe, and duplicate points fused. Runs
// in the calling thread when no background BA is pending, so the result does not depend on
// timing.

#include "map.hpp"
#include "relocaliser.hpp"

#include "vbic/perception/feature_mapper.hpp"
#include "vbic/perception/stereo_calibration.hpp"

#include <vector>

namespace vbic::perception::detail {

class LoopCloser {
 public:
  LoopCloser(const StereoCalibration& calib, const MapperParams& params) : calib_(calib), params_(params) {}

  // After keyframe k's points are made: looks for an old keyframe showing the same place and,
  // if the geometry agrees, corrects the keyframes by a pose graph and fuses duplicate points.
  void detect_and_close(Map& map, int k, const Relocaliser& places);

  [[nodiscard]] int loop_closures() const { return loop_closures_; }
  // Of the last detect_and_close(): whether it closed a loop, and its wall time (ms).
  [[nodiscard]] bool last_closed() const { return last_closed_; }
  [[nodiscard]] double last_ms() const { return last_ms_; }

 private:
  // Pose graph correction of a loop from keyframe old_kf to k (X_MK_loop: k's pose in the old
  // map) and, if `fuse`, fusion of the old place's points into k and its covisible keyframes.
  void correct_loop(Map& map, int old_kf, int k, const geometry::Posed& X_MK_loop, bool fuse) const;

  StereoCalibration calib_;
  MapperParams params_;
  int loop_closures_ = 0;
  int last_loop_keyframe_ = -1;
  bool last_closed_ = false;
  double last_ms_ = 0.0;
};

// The keyframe poses after the pose graph of a loop from old_kf to k (consecutive and strongly
// covisible keyframes tied at their current relative poses, the loop edge at X_MK_loop; keyframe
// 0 and old_kf fixed), with points moved rigidly with their first keyframe. False (the map
// untouched) when the solver gives no usable solution.
bool correct_loop_poses(Map& map, const MapperParams& params, int old_kf, int k, const geometry::Posed& X_MK_loop);

// Fuses the `candidates` points into keyframe `keyframe`: each projected one that matches a
// feature there is merged with the feature's point (if close) or observed by it; returns how many.
int fuse_points(Map& map, const StereoCalibration& calib, const MapperParams& params, int keyframe,
                const std::vector<int>& candidates);

}  // namespace vbic::perception::detail
