#pragma once
// Private: tracking, a frame's pose against the map (FeatureMapper::track steps 1–4): the
// constant-velocity prediction, search by projection, motion-only BA, the second search when
// the motion model was off, the jump check and, on a failure, relocalisation. It owns the motion
// model; of the map it writes only the points' visible / found counts.

#include "map.hpp"
#include "relocaliser.hpp"

#include "vbic/perception/feature_mapper.hpp"
#include "vbic/perception/stereo_calibration.hpp"

#include <string>
#include <vector>

namespace vbic::perception::detail {

struct TrackedPose {
  bool ok = false;
  geometry::Posed X_MC = geometry::Posed::Identity();  // meaningful when ok
  std::vector<int> point_of_feature;                   // the inliers' map points, −1 elsewhere
  int matches = 0;  // before motion-only BA
  int inliers = 0;  // after (of relocalisation's when relocalised)
  bool relocalised = false;
  double relocalisation_ms = 0.0;
  std::string message;  // why it failed
};

class Tracker {
 public:
  Tracker(const StereoCalibration& calib, const MapperParams& params) : calib_(calib), params_(params) {}

  // The map was started from a frame with `stereo` features with depth.
  void initialised(int stereo) { last_inliers_ = stereo; }
  // The pose of `frame` against the map (its records end with the previous frame's); counts the
  // map points' visibility and, when it succeeds, the inliers' `found`.
  TrackedPose track(Map& map, const Relocaliser& relocaliser, const Frame& frame);
  [[nodiscard]] int frames_relocalised() const { return frames_relocalised_; }

 private:
  StereoCalibration calib_;
  MapperParams params_;
  geometry::Posed velocity_ = geometry::Posed::Identity();  // X_{C(k−1) C(k)}
  bool have_velocity_ = false;
  int last_inliers_ = 0;  // of the last tracked frame (0 after a loss)
  int frames_relocalised_ = 0;
};

}  // namespace vbic::perception::detail
