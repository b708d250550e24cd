// MapperParams::validate and the tracking status names (public, feature_mapper.hpp).
#include "vbic/perception/feature_mapper.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace vbic::perception {

void MapperParams::validate() const {
  const auto fail = [](const std::string& what, double got) {
    throw std::invalid_argument("MapperParams: " + what + ", got " + std::to_string(got));
  };
  if (min_initial_points < 3) fail("min_initial_points must be >= 3", min_initial_points);
  if (min_inliers < 3) fail("min_inliers must be >= 3", min_inliers);
  // Windows are cast to grid cells as integers: an infinite or huge radius is undefined there.
  if (!(search_radius_px > 0.0 && search_radius_px <= 1e5)) fail("search_radius_px must be in (0, 1e5]", search_radius_px);
  if (!(lost_search_radius_px >= search_radius_px && lost_search_radius_px <= 1e5)) {
    fail("lost_search_radius_px must be in [search_radius_px, 1e5]", lost_search_radius_px);
  }
  if (max_descriptor_distance < 0 || max_descriptor_distance > 256) fail("max_descriptor_distance must be in [0, 256]", max_descriptor_distance);
  if (!(ratio > 0.0 && ratio <= 1.0)) fail("ratio must be in (0, 1]", ratio);
  if (!(keyframe_track_ratio > 0.0 && keyframe_track_ratio <= 1.0)) fail("keyframe_track_ratio must be in (0, 1]", keyframe_track_ratio);
  if (!(keyframe_weak_ratio >= 0.0 && keyframe_weak_ratio <= keyframe_track_ratio)) fail("keyframe_weak_ratio must be in [0, keyframe_track_ratio]", keyframe_weak_ratio);
  if (max_frames_between_keyframes < 1) fail("max_frames_between_keyframes must be >= 1", max_frames_between_keyframes);
  if (local_window < 1) fail("local_window must be >= 1", local_window);
  if (!(redundant_ratio > 0.0 && redundant_ratio <= 1.0)) fail("redundant_ratio must be in (0, 1]", redundant_ratio);
  if (redundant_observers < 1) fail("redundant_observers must be >= 1", redundant_observers);
  if (local_ba_delay_frames < 0) fail("local_ba_delay_frames must be >= 0", local_ba_delay_frames);
  if (local_ba_iterations < 0 || global_ba_iterations < 0) fail("BA iterations must be >= 0", std::min(local_ba_iterations, global_ba_iterations));
  if (!(max_translation_per_frame_m > 0.0 && std::isfinite(max_translation_per_frame_m))) {
    fail("max_translation_per_frame_m must be finite and > 0", max_translation_per_frame_m);
  }
  if (!(max_rotation_per_frame_deg > 0.0 && std::isfinite(max_rotation_per_frame_deg))) {
    fail("max_rotation_per_frame_deg must be finite and > 0", max_rotation_per_frame_deg);
  }
  if (relocalisation_candidates < 1) fail("relocalisation_candidates must be >= 1", relocalisation_candidates);
  if (relocalisation_min_inliers < min_inliers) fail("relocalisation_min_inliers must be >= min_inliers", relocalisation_min_inliers);
  if (pnp_ransac_iterations < 1) fail("pnp_ransac_iterations must be >= 1", pnp_ransac_iterations);
  if (!(pnp_reprojection_px > 0.0 && std::isfinite(pnp_reprojection_px))) {
    fail("pnp_reprojection_px must be finite and > 0", pnp_reprojection_px);
  }
  if (place_max_descriptor_distance < 0 || place_max_descriptor_distance > 256) fail("place_max_descriptor_distance must be in [0, 256]", place_max_descriptor_distance);
  if (!(place_ratio > 0.0 && place_ratio <= 1.0)) fail("place_ratio must be in (0, 1]", place_ratio);
  if (vocabulary_words < 1) fail("vocabulary_words must be >= 1", vocabulary_words);
  if (vocabulary_keyframes < 1) fail("vocabulary_keyframes must be >= 1", vocabulary_keyframes);
  if (loop_candidates < 1) fail("loop_candidates must be >= 1", loop_candidates);
  if (loop_min_inliers < min_inliers) fail("loop_min_inliers must be >= min_inliers", loop_min_inliers);
  if (covisible_min_points < 1) fail("covisible_min_points must be >= 1", covisible_min_points);
  if (pose_graph_iterations < 1) fail("pose_graph_iterations must be >= 1", pose_graph_iterations);
  if (min_output_observations < 1) fail("min_output_observations must be >= 1", min_output_observations);
  ba.validate();
}

const char* to_string(TrackingStatus status) {
  switch (status) {
    case TrackingStatus::not_initialized: return "not_initialized";
    case TrackingStatus::ok: return "ok";
    case TrackingStatus::lost: return "lost";
  }
  return "unknown";
}

}  // namespace vbic::perception
