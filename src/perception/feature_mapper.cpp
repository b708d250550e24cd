#include "vbic/perception/feature_mapper.hpp"

#include "mapper_state.hpp"

#include <chrono>
#include <cmath>
#include <numbers>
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

FeatureMapper::FeatureMapper(const StereoCalibration& calib, const MapperParams& params)
    : state_(std::make_unique<State>()) {
  calib.validate();
  params.validate();
  state_->calib = calib;
  state_->params = params;
}

FeatureMapper::~FeatureMapper() = default;

TrackResult FeatureMapper::track(const Frame& frame) {
  validate(frame);  // the boundary: tracking indexes level_scale by octave and casts pixels to cells
  State& s = *state_;
  const MapperParams& p = s.params;
  const int frame_index = static_cast<int>(s.records.size());
  TrackResult result;
  FrameRecord record;
  record.timestamp_s = frame.timestamp_s;
  if (s.pending_job && frame_index >= s.pending_apply_frame) {
    result.ba_wait_ms = s.finish_pending_ba();
    result.background_ba_ms = s.last_ba_applied ? s.last_ba_ms : 0.0;
  }
  const auto t_start = std::chrono::steady_clock::now();
  const auto ms_since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
  };

  if (s.keyframes.empty()) {
    const int stereo = frame.stereo_count();
    if (stereo < p.min_initial_points) {
      result.status = TrackingStatus::not_initialized;
      result.message = "not initialised: " + std::to_string(stereo) + " features with depth, need " +
                       std::to_string(p.min_initial_points);
      s.records.push_back(record);
      return result;
    }
    s.initialize(frame, frame_index);
    s.last_inliers = stereo;
    record.status = TrackingStatus::ok;
    record.reference_keyframe = 0;
    s.records.push_back(record);
    result.status = TrackingStatus::ok;
    result.keyframe = true;
    result.inliers = stereo;
    result.message = "map initialised with " + std::to_string(s.points.size()) + " points";
    result.mapping_ms = ms_since(t_start);
    return result;
  }

  const bool was_ok = !s.records.empty() && s.records.back().status == TrackingStatus::ok;
  const geometry::Posed X_last = s.last_good_pose();
  const geometry::Posed X_predicted = (was_ok && s.have_velocity) ? X_last * s.velocity : X_last;
  const double radius = was_ok ? p.search_radius_px : p.lost_search_radius_px;
  std::vector<int> point_of_feature = s.search_by_projection(frame, X_predicted, radius);
  int matches = 0;
  for (const int q : point_of_feature) matches += q >= 0 ? 1 : 0;
  if (matches < 2 * p.min_inliers && radius < p.lost_search_radius_px) {
    // The motion model may be off (a sudden stop or turn): search again around the last pose.
    point_of_feature = s.search_by_projection(frame, X_last, p.lost_search_radius_px);
    matches = 0;
    for (const int q : point_of_feature) matches += q >= 0 ? 1 : 0;
  }
  result.matches = matches;
  geometry::Posed X_MC = X_predicted;
  int inliers = s.optimize_pose(frame, X_MC, point_of_feature);
  if (was_ok && inliers >= p.min_inliers && 2 * inliers < s.last_inliers) {
    // Far fewer inliers than the last frame: the motion model was off (a stop or a turn), so
    // most of the map fell outside the windows. Search again around the pose those few gave
    // (ORB-SLAM2 tracks the local map at the refined pose every frame).
    std::vector<int> again = s.search_by_projection(frame, X_MC, p.search_radius_px, nullptr, false);
    geometry::Posed X_again = X_MC;
    const int inliers_again = s.optimize_pose(frame, X_again, again);
    if (inliers_again > inliers) {
      X_MC = X_again;
      point_of_feature = std::move(again);
      inliers = inliers_again;
    }
  }
  result.inliers = inliers;

  geometry::Posed step = X_last.inverse() * X_MC;
  const double step_m = step.translation().norm();
  const double step_deg = Eigen::AngleAxisd(step.linear()).angle() * 180.0 / std::numbers::pi;
  const bool failed =
      inliers < p.min_inliers || step_m > p.max_translation_per_frame_m || step_deg > p.max_rotation_per_frame_deg;
  bool relocalised = false;
  if (failed && p.relocalisation) {
    // Place recognition over the keyframes and PnP: the camera may be anywhere in the map now,
    // so no jump check, but stricter inlier checks (relocalise()).
    const auto t_reloc = std::chrono::steady_clock::now();
    geometry::Posed X_reloc = X_MC;
    std::vector<int> reloc_points;
    int reloc_inliers = 0;
    relocalised = s.relocalise(frame, X_reloc, reloc_points, reloc_inliers);
    if (relocalised) {
      X_MC = X_reloc;
      point_of_feature = std::move(reloc_points);
      inliers = reloc_inliers;
      result.inliers = inliers;
      step = X_last.inverse() * X_MC;
      ++s.relocalisations;
    }
    result.relocalisation_ms = ms_since(t_reloc);
  }
  if (failed && !relocalised) {
    result.status = TrackingStatus::lost;
    result.message = inliers < p.min_inliers
                         ? "lost: " + std::to_string(inliers) + " inliers of " + std::to_string(matches) +
                               " matches, need " + std::to_string(p.min_inliers)
                         : "lost: implausible jump of " + std::to_string(step_m) + " m, " +
                               std::to_string(step_deg) + " deg since the last good pose";
    record.status = TrackingStatus::lost;
    s.records.push_back(record);
    s.have_velocity = false;
    s.last_inliers = 0;
    result.tracking_ms = ms_since(t_start);
    return result;
  }
  for (const int q : point_of_feature) {
    if (q >= 0) ++s.points[static_cast<std::size_t>(q)].found;
  }
  s.last_inliers = inliers;
  s.velocity = step;
  s.have_velocity = was_ok && !relocalised;  // no motion model across a loss
  ++s.frames_since_keyframe;
  result.status = TrackingStatus::ok;
  result.relocalised = relocalised;
  result.X_MC = X_MC;
  record.status = TrackingStatus::ok;
  record.relocalised = relocalised;
  const bool keyframe = s.need_keyframe(frame, point_of_feature);
  result.tracking_ms = ms_since(t_start);
  if (keyframe) {
    const auto t_mapping = std::chrono::steady_clock::now();
    if (s.pending_job) {  // only with a delay > 1: the map must be complete before it grows
      result.ba_wait_ms += s.finish_pending_ba();
      result.background_ba_ms += s.last_ba_applied ? s.last_ba_ms : 0.0;
      // The pose was found against the map before that BA: find it again against the map the
      // keyframe's new points will join (points culled meanwhile dropped), so they agree with it.
      for (int& q : point_of_feature) {
        if (q >= 0 && s.points[static_cast<std::size_t>(q)].bad) q = -1;
      }
      geometry::Posed X_refined = X_MC;
      std::vector<int> refined_points = point_of_feature;
      if (s.optimize_pose(frame, X_refined, refined_points) >= p.min_inliers) {
        X_MC = X_refined;
        point_of_feature = std::move(refined_points);
        result.X_MC = X_MC;
      }
    }
    s.insert_keyframe(frame, frame_index, X_MC, point_of_feature);
    result.keyframe = true;
    result.loop_closed = s.last_keyframe_closed_loop;
    result.loop_ms = s.last_loop_ms;
    result.X_MC = s.keyframes.back().X_MC;  // after local BA when it runs in track()
    result.mapping_ms = ms_since(t_mapping);
  }
  record.reference_keyframe = static_cast<int>(s.keyframes.size()) - 1;
  record.X_KC = s.keyframes.back().X_MC.inverse() * X_MC;
  if (result.keyframe) record.X_KC = geometry::Posed::Identity();
  s.records.push_back(record);
  result.message = relocalised ? "relocalised with " + std::to_string(inliers) + " inliers"
                               : "tracked " + std::to_string(inliers) + " of " + std::to_string(matches) + " matches";
  if (result.loop_closed) result.message += "; loop closed";
  return result;
}

MapperSummary FeatureMapper::finish() {
  State& s = *state_;
  (void)s.finish_pending_ba();
  MapperSummary summary;
  summary.frames = static_cast<int>(s.records.size());
  for (const FrameRecord& r : s.records) {
    summary.frames_ok += r.status == TrackingStatus::ok ? 1 : 0;
    summary.frames_lost += r.status == TrackingStatus::lost ? 1 : 0;
  }
  if (s.keyframes.empty()) {
    summary.message = "no map: the sequence never initialised (too few features with depth)";
    return summary;
  }
  summary.global_ba_status =
      s.keyframes.size() > 1 ? s.bundle_adjust({}, s.params.global_ba_iterations) : BaStatus::converged;
  summary.keyframes = static_cast<int>(keyframes().size());
  summary.keyframes_culled = s.keyframes_culled;
  summary.frames_relocalised = s.relocalisations;
  summary.loop_closures = s.loop_closures;
  summary.points = static_cast<int>(map_points().size());
  summary.ok = summary.global_ba_status != BaStatus::failed;
  summary.message = std::to_string(summary.frames_ok) + " of " + std::to_string(summary.frames) + " frames tracked, " +
                    std::to_string(summary.frames_lost) + " lost, " + std::to_string(summary.keyframes) +
                    " keyframes (" + std::to_string(summary.keyframes_culled) + " more culled), " + std::to_string(summary.points) + " map points, " +
                    std::to_string(summary.frames_relocalised) + " relocalised, " +
                    std::to_string(summary.loop_closures) + " loop closures";
  return summary;
}

std::vector<TrajectoryPose> FeatureMapper::trajectory() const {
  std::vector<TrajectoryPose> out;
  out.reserve(state_->records.size());
  for (const FrameRecord& r : state_->records) {
    TrajectoryPose pose;
    pose.timestamp_s = r.timestamp_s;
    pose.status = r.status;
    pose.relocalised = r.relocalised;
    if (r.status == TrackingStatus::ok) {
      pose.X_MC = state_->keyframe_pose(r.reference_keyframe) * r.X_KC;
    }
    out.push_back(pose);
  }
  return out;
}

std::vector<KeyframePose> FeatureMapper::keyframes() const {
  std::vector<KeyframePose> out;
  for (const KeyframeData& kf : state_->keyframes) {
    if (kf.bad) continue;
    out.push_back({state_->records[static_cast<std::size_t>(kf.frame_index)].timestamp_s, kf.frame_index, kf.X_MC});
  }
  return out;
}

std::vector<MappedPoint> FeatureMapper::map_points(int min_observations) const {
  const int min_obs = min_observations > 0 ? min_observations : state_->params.min_output_observations;
  std::vector<MappedPoint> out;
  for (const MapPointData& mp : state_->points) {
    if (mp.bad || static_cast<int>(mp.observations.size()) < min_obs) continue;
    out.push_back({mp.p_M, static_cast<int>(mp.observations.size()), mp.view_direction_M});
  }
  return out;
}

}  // namespace vbic::perception
