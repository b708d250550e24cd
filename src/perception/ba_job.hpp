#pragma once
// Private: one bundle adjustment, detached from the map: a snapshot of the cameras, points and
// observations it covers and where they came from, so that it can be solved in another thread
// while tracking goes on, and its result written back later.

#include "map.hpp"

#include "vbic/perception/bundle_adjustment.hpp"
#include "vbic/perception/stereo_calibration.hpp"

#include <utility>
#include <vector>

namespace vbic::perception::detail {

struct BaJob {
  BaProblem problem;
  std::vector<int> keyframe_of_camera, point_of_index;
  std::vector<std::pair<int, int>> source;  // (point, observation index in the point) per BA observation
  int iterations = 0;
  BaOptions options;
  BaResult result;
  double seconds = 0.0;  // wall time of run()

  // The snapshot of a BA over the keyframes `free` (non-empty) and the points they see, the
  // other keyframes that see those points held fixed (and keyframe 0 always: the gauge); false
  // when there is nothing to optimise.
  [[nodiscard]] static bool make(const Map& map, const StereoCalibration& calib, const BaOptions& options,
                                 const std::vector<int>& free, int iterations, BaJob& job);
  // The two passes (Huber solve, outliers out, solve again); touches nothing but the job.
  void run();
  // Writes the solved job back: poses, points, outlier observations removed (points left
  // unseen culled); returns its status.
  BaStatus apply(Map& map) const;
};

}  // namespace vbic::perception::detail
