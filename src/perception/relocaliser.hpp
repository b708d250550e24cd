#pragma once
// Private: place recognition over the keyframes (a vocabulary trained from the first ones) and
// the pose of a frame from a keyframe's map points (descriptor matches, PnP + RANSAC, motion-only
// BA, search by projection, BA again): relocalisation of a lost frame, and the geometric check
// of a loop. It writes the map only to give keyframes their word histograms.

#include "map.hpp"
#include "place_recognition.hpp"

#include "vbic/perception/feature_mapper.hpp"
#include "vbic/perception/stereo_calibration.hpp"

#include <vector>

namespace vbic::perception::detail {

class Relocaliser {
 public:
  Relocaliser(const StereoCalibration& calib, const MapperParams& params) : calib_(calib), params_(params) {}

  [[nodiscard]] const Vocabulary& vocabulary() const { return vocabulary_; }

  // Trains the vocabulary once enough keyframes exist (then gives the earlier ones their
  // histograms) and gives keyframe k its histogram.
  void update_place_recognition(Map& map, int k);
  // Up to `count` keyframes by histogram score against `bow`, best first, skipping `excluded`
  // ones and scores below `min_score`; before the vocabulary exists every keyframe, newest first.
  [[nodiscard]] std::vector<int> place_candidates(const Map& map, const BowVector& bow, const std::vector<char>& excluded,
                                                  double min_score, int count) const;
  // The pose of `frame` from keyframe k's points, with `frame_words` its features' words (all
  // features matched to all without a vocabulary): the `point_mask` points (all if null) are
  // searched by projection, those in the frustum appended to `in_view` (if given). Returns the
  // final inliers (0 on failure) with X_MC and point_of_feature set.
  int pose_from_keyframe(const Map& map, const Frame& frame, const std::vector<int>& frame_words, int k,
                         const std::vector<char>* point_mask, std::vector<int>* in_view, geometry::Posed& X_MC,
                         std::vector<int>& point_of_feature) const;
  // Relocalisation of a lost frame against the whole map; false when no candidate passes.
  // The points every candidate's search had in the frustum are appended to `in_view`.
  bool relocalise(const Map& map, const Frame& frame, geometry::Posed& X_MC, std::vector<int>& point_of_feature,
                  int& inliers, std::vector<int>& in_view) const;

 private:
  // Per feature of `frame`, a map point of keyframe k matched by descriptor alone (ratio test),
  // among the features of the same word (`frame_words`, all features without a vocabulary).
  [[nodiscard]] std::vector<int> match_keyframe_points(const Map& map, const Frame& frame,
                                                       const std::vector<int>& frame_words, int k) const;

  StereoCalibration calib_;
  MapperParams params_;
  Vocabulary vocabulary_;
};

}  // namespace vbic::perception::detail
