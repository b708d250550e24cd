// FeatureMapper, the facade: it owns the map and the four steps, and runs them in order per
// frame. Who writes what: tracking the points' visible / found counts; local mapping keyframes,
// points, poses and culling; relocalisation the keyframes' word histograms; loop closing the
// keyframe poses, point positions and fused points; this file the frame records.
#include "vbic/perception/feature_mapper.hpp"

#include "local_mapper.hpp"
#include "loop_closer.hpp"
#include "map.hpp"
#include "pose_search.hpp"
#include "relocaliser.hpp"
#include "tracker.hpp"

#include <chrono>
#include <string>
#include <utility>

namespace vbic::perception {

using detail::FrameRecord;

struct FeatureMapper::State {
  State(const StereoCalibration& c, const MapperParams& p)
      : calib(c), params(p), tracker(c, p), local_mapper(c, p), relocaliser(c, p), loop_closer(c, p) {}

  // A new keyframe, and what follows it: its word histogram, loop closing, its local BA.
  void add_keyframe(const Frame& frame, int frame_index, const geometry::Posed& X_MC,
                    const std::vector<int>& point_of_feature) {
    const int k = local_mapper.insert_keyframe(map, frame, frame_index, X_MC, point_of_feature);
    relocaliser.update_place_recognition(map, k);
    if (k == 0) return;
    // Before the local BA's snapshot, so that it starts from the corrected poses.
    loop_closer.detect_and_close(map, k, relocaliser);
    local_mapper.adjust_new_keyframe(map, frame_index);
  }

  StereoCalibration calib;
  MapperParams params;
  detail::Map map;
  detail::Tracker tracker;
  detail::LocalMapper local_mapper;
  detail::Relocaliser relocaliser;
  detail::LoopCloser loop_closer;
};

FeatureMapper::FeatureMapper(const StereoCalibration& calib, const MapperParams& params) {
  calib.validate();
  params.validate();
  state_ = std::make_unique<State>(calib, params);
}

FeatureMapper::~FeatureMapper() = default;

TrackResult FeatureMapper::track(const Frame& frame) {
  validate(frame);  // the boundary: tracking indexes level_scale by octave and casts pixels to cells
  State& s = *state_;
  const MapperParams& p = s.params;
  const int frame_index = static_cast<int>(s.map.records().size());
  TrackResult result;
  FrameRecord record;
  record.timestamp_s = frame.timestamp_s;
  if (s.local_mapper.ba_due(frame_index)) {
    result.ba_wait_ms = s.local_mapper.finish_pending_ba(s.map);
    result.background_ba_ms = s.local_mapper.last_ba_ms();
  }
  const auto t_start = std::chrono::steady_clock::now();
  const auto ms_since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
  };

  if (s.map.keyframe_count() == 0) {
    const int stereo = frame.stereo_count();
    if (stereo < p.min_initial_points) {
      result.status = TrackingStatus::not_initialized;
      result.message = "not initialised: " + std::to_string(stereo) + " features with depth, need " +
                       std::to_string(p.min_initial_points);
      s.map.add_record(record);
      return result;
    }
    s.add_keyframe(frame, frame_index, geometry::Posed::Identity(), std::vector<int>(frame.features.size(), -1));
    s.tracker.initialised(stereo);
    record.status = TrackingStatus::ok;
    record.reference_keyframe = 0;
    s.map.add_record(record);
    result.status = TrackingStatus::ok;
    result.keyframe = true;
    result.inliers = stereo;
    result.message = "map initialised with " + std::to_string(s.map.point_count()) + " points";
    result.mapping_ms = ms_since(t_start);
    return result;
  }

  detail::TrackedPose tracked = s.tracker.track(s.map, s.relocaliser, frame);
  result.matches = tracked.matches;
  result.inliers = tracked.inliers;
  result.relocalisation_ms = tracked.relocalisation_ms;
  if (!tracked.ok) {
    result.status = TrackingStatus::lost;
    result.message = tracked.message;
    record.status = TrackingStatus::lost;
    s.map.add_record(record);
    result.tracking_ms = ms_since(t_start);
    return result;
  }
  s.local_mapper.frame_tracked();
  geometry::Posed X_MC = tracked.X_MC;
  std::vector<int>& point_of_feature = tracked.point_of_feature;
  result.status = TrackingStatus::ok;
  result.relocalised = tracked.relocalised;
  result.X_MC = X_MC;
  record.status = TrackingStatus::ok;
  record.relocalised = tracked.relocalised;
  const bool keyframe = s.local_mapper.need_keyframe(s.map, frame, point_of_feature);
  result.tracking_ms = ms_since(t_start);
  if (keyframe) {
    const auto t_mapping = std::chrono::steady_clock::now();
    if (s.local_mapper.ba_pending()) {  // only with a delay > 1: the map must be complete before it grows
      result.ba_wait_ms += s.local_mapper.finish_pending_ba(s.map);
      result.background_ba_ms += s.local_mapper.last_ba_ms();
      // The pose was found against the map before that BA: find it again against the map the
      // keyframe's new points will join (points culled meanwhile dropped), so they agree with it.
      for (int& q : point_of_feature) {
        if (q >= 0 && s.map.point(q).bad) q = -1;
      }
      geometry::Posed X_refined = X_MC;
      std::vector<int> refined_points = point_of_feature;
      if (detail::optimize_pose(s.map, s.calib, p, frame, X_refined, refined_points) >= p.min_inliers) {
        X_MC = X_refined;
        point_of_feature = std::move(refined_points);
        result.X_MC = X_MC;
      }
    }
    s.add_keyframe(frame, frame_index, X_MC, point_of_feature);
    result.keyframe = true;
    result.loop_closed = s.loop_closer.last_closed();
    result.loop_ms = s.loop_closer.last_ms();
    result.X_MC = s.map.keyframes().back().X_MC;  // after local BA when it runs in track()
    result.mapping_ms = ms_since(t_mapping);
  }
  record.reference_keyframe = s.map.keyframe_count() - 1;
  record.X_KC = s.map.keyframes().back().X_MC.inverse() * X_MC;
  if (result.keyframe) record.X_KC = geometry::Posed::Identity();
  s.map.add_record(record);
  result.message = tracked.relocalised
                       ? "relocalised with " + std::to_string(tracked.inliers) + " inliers"
                       : "tracked " + std::to_string(tracked.inliers) + " of " + std::to_string(tracked.matches) +
                             " matches";
  if (result.loop_closed) result.message += "; loop closed";
  return result;
}

MapperSummary FeatureMapper::finish() {
  State& s = *state_;
  (void)s.local_mapper.finish_pending_ba(s.map);
  MapperSummary summary;
  summary.frames = static_cast<int>(s.map.records().size());
  for (const FrameRecord& r : s.map.records()) {
    summary.frames_ok += r.status == TrackingStatus::ok ? 1 : 0;
    summary.frames_lost += r.status == TrackingStatus::lost ? 1 : 0;
  }
  if (s.map.keyframe_count() == 0) {
    summary.message = "no map: the sequence never initialised (too few features with depth)";
    return summary;
  }
  summary.global_ba_status =
      s.map.keyframe_count() > 1 ? s.local_mapper.bundle_adjust(s.map, {}, s.params.global_ba_iterations) : BaStatus::converged;
  summary.keyframes = static_cast<int>(keyframes().size());
  summary.keyframes_culled = s.map.keyframes_culled();
  summary.frames_relocalised = s.tracker.frames_relocalised();
  summary.loop_closures = s.loop_closer.loop_closures();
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
  const detail::Map& map = state_->map;
  out.reserve(map.records().size());
  for (const FrameRecord& r : map.records()) {
    TrajectoryPose pose;
    pose.timestamp_s = r.timestamp_s;
    pose.status = r.status;
    pose.relocalised = r.relocalised;
    if (r.status == TrackingStatus::ok) {
      pose.X_MC = map.keyframe_pose(r.reference_keyframe) * r.X_KC;
    }
    out.push_back(pose);
  }
  return out;
}

std::vector<KeyframePose> FeatureMapper::keyframes() const {
  std::vector<KeyframePose> out;
  const detail::Map& map = state_->map;
  for (const detail::Keyframe& kf : map.keyframes()) {
    if (kf.bad) continue;
    out.push_back({map.records()[static_cast<std::size_t>(kf.frame_index)].timestamp_s, kf.frame_index, kf.X_MC});
  }
  return out;
}

std::vector<MappedPoint> FeatureMapper::map_points(int min_observations) const {
  const int min_obs = min_observations > 0 ? min_observations : state_->params.min_output_observations;
  std::vector<MappedPoint> out;
  for (const detail::MapPoint& mp : state_->map.points()) {
    if (mp.bad || static_cast<int>(mp.observations.size()) < min_obs) continue;
    out.push_back({mp.p_M, static_cast<int>(mp.observations.size()), mp.view_direction_M});
  }
  return out;
}

}  // namespace vbic::perception
