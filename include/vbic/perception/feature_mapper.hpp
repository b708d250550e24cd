#pragma once
/// \file
/// Feature-based visual mapping (after ORB-SLAM2's tracking, local mapping, relocalisation and
/// loop closing, metric: stereo or RGB-D): frames from the stereo or RGB-D front end in, camera poses and a sparse map out.
///
/// The map frame M is the first tracked camera's frame: X_MC of the first frame is the identity
/// (so against ground truth, X_MC = X_WC0⁻¹ X_WC). Per frame, track():
///  1. predicts the pose with a constant-velocity model (the last pose when lost),
///  2. matches map points projected into the frame to its features (window search, Hamming),
///  3. refines the pose by motion-only bundle adjustment (Huber; outliers dropped over 3 rounds),
///     and when that leaves far fewer inliers than the last frame had (the motion model was
///     off), searches the map again at the refined pose and refines once more,
///  4. reports `lost` when fewer than `min_inliers` survive or the pose jumps implausibly: the
///     frame then gets no pose and the map is not touched; a frame that fails is first retried
///     around the last good pose with a wider window, then relocalised by place recognition
///     over the keyframes and PnP (MapperParams::relocalisation),
///  5. decides on a keyframe (the view has changed: too few of the reference keyframe's
///     established points tracked, or too few close points; and local mapping idle, tracking
///     weak, or too long since the last one: MapperParams::keyframe_track_ratio); a keyframe adds new points from
///     its stereo depth, runs a local bundle adjustment of the last `local_window` keyframes
///     (others that see their points held fixed, the first keyframe always fixed: the gauge)
///     culls points that are rarely re-observed, and (optionally) redundant keyframes; a new
///     keyframe that shows an old place outside its covisible keyframes closes a loop (pose
///     graph over the keyframes, duplicate points fused; MapperParams::loop_closure).
/// finish() runs a global bundle adjustment over every keyframe and point.
///
/// Local BA runs in a background thread by default (MapperParams::local_ba_delay_frames), its
/// result written into the map at fixed points of the frame sequence, so the results are
/// deterministic; everything else runs in the calling thread. Not thread-safe.

#include "vbic/geometry/se3.hpp"
#include "vbic/perception/bundle_adjustment.hpp"
#include "vbic/perception/frame.hpp"
#include "vbic/perception/stereo_calibration.hpp"

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace vbic::perception {

struct MapperParams {
  int min_initial_points = 100;     ///< stereo features needed to start the map
  int min_inliers = 20;             ///< fewer after motion-only BA: lost
  double search_radius_px = 12.0;   ///< window of search by projection with the motion model
  double lost_search_radius_px = 40.0;
  int max_descriptor_distance = 100;  ///< Hamming
  double ratio = 0.9;               ///< best / second best descriptor distance
  /// Keyframe decision, after ORB-SLAM2's for stereo / RGB-D (docs/mapping.md, "Keyframes"). The
  /// reference keyframe is the newest; its points that tracking has found again in a later frame
  /// are its established ones. A frame becomes a keyframe when the view has changed enough — it
  /// tracks fewer than `keyframe_track_ratio` of those, or fewer than 100 close points (with
  /// depth) while more than 70 untracked ones could become points — and local mapping is idle
  /// (no background BA pending, i.e. `local_ba_delay_frames` after the last keyframe), or tracking
  /// is weak (fewer than `keyframe_weak_ratio` of them, or the close-point rule: inserted now,
  /// waiting for the BA), or `max_frames_between_keyframes` frames have passed. A camera that
  /// does not move adds none.
  double keyframe_track_ratio = 0.65;
  double keyframe_weak_ratio = 0.5;
  int max_frames_between_keyframes = 10;
  int local_window = 8;             ///< keyframes optimised by local BA
  /// ORB-SLAM2's keyframe culling, after each local BA over its window (never keyframe 0 or
  /// the newest): a keyframe is redundant, and removed, when more than `redundant_ratio` of its
  /// map points with stereo depth are seen by at least `redundant_observers` other keyframes at
  /// the same or a finer scale. Frames that referred to it follow its pose relative to the
  /// keyframe before it; it is no longer output by keyframes(). Off by default: on the bundled
  /// scans it removes 0–4 keyframes of 9–31 and changes the error by ±1 mm either way (the
  /// half-cylinder mission: 4.5 → 5.2 mm ATE); it bounds the keyframes of a long, slow scan.
  bool keyframe_culling = false;
  double redundant_ratio = 0.9;
  int redundant_observers = 3;
  int local_ba_iterations = 10;
  /// 0: a keyframe's local BA runs inside track(). N >= 1: it runs in a background thread on a
  /// snapshot of its window while the caller goes on (reading images, the front end, tracking),
  /// and its result is written into the map at the start of the N-th following track() call
  /// (waiting for the thread if it is not done), before the next keyframe, or in finish(). The
  /// map changes only at those points, so the same input gives the same output whatever the
  /// timing. With 1, every frame is tracked against the same map as with 0 (the output is
  /// identical), but on 2 cores the tracking thread still waits ~15 ms a frame for it; with 4
  /// (a keyframe comes every 4–5 frames) it hardly ever waits, for an equally accurate map.
  int local_ba_delay_frames = 4;
  /// With local_ba_delay_frames >= 1: false runs the same delayed BA job in the caller's thread
  /// when its result is due, instead of in a background thread (the output is identical; no
  /// thread is started, for runs that must keep to one core).
  bool background_ba = true;
  int global_ba_iterations = 20;
  double max_translation_per_frame_m = 0.3;  ///< beyond: a wild pose, treated as lost
  double max_rotation_per_frame_deg = 30.0;
  int min_output_observations = 3;  ///< keyframes a point must be seen in to be output (ORB-SLAM2's stereo rule)
  /// Relocalisation, when tracking fails (after the retry around the last good pose): the
  /// frame's word histogram ranks the keyframes, and for the best `relocalisation_candidates`
  /// its features are matched to the keyframe's points by descriptor (≤
  /// `place_max_descriptor_distance`, ratio `place_ratio`), the pose found by PnP + RANSAC
  /// (`pnp_ransac_iterations`, `pnp_reprojection_px`), refined by motion-only BA, more points
  /// found by projection and the pose refined again. Accepted with >= `relocalisation_min_inliers`
  /// inliers that are at least half of the projected matches and a refined pose within 5 cm / 5.7°
  /// of the RANSAC one; the jump check does not apply (the camera may be anywhere in the map).
  bool relocalisation = true;
  int relocalisation_candidates = 3;
  int relocalisation_min_inliers = 50;
  int pnp_ransac_iterations = 200;
  double pnp_reprojection_px = 4.0;
  int place_max_descriptor_distance = 64;
  double place_ratio = 0.8;
  /// The place-recognition vocabulary: `vocabulary_words` binary words clustered from the
  /// descriptors of the first `vocabulary_keyframes` keyframes (before, every keyframe is a
  /// candidate).
  int vocabulary_words = 256;
  int vocabulary_keyframes = 3;
  /// Loop closure, at each new keyframe: the best `loop_candidates` keyframes by histogram score
  /// that share fewer than `covisible_min_points` points with it (and are not among its
  /// `local_window` predecessors), scoring at least as well as its least similar covisible
  /// keyframe, are checked as in relocalisation against the candidate's covisible points; with
  /// >= `loop_min_inliers` inliers the keyframe poses are corrected by a pose graph
  /// (`pose_graph_iterations`), points move with their first keyframe, duplicates are fused.
  bool loop_closure = true;
  int loop_candidates = 3;
  int loop_min_inliers = 60;
  int covisible_min_points = 15;
  int pose_graph_iterations = 20;
  BaOptions ba;

  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

enum class TrackingStatus { not_initialized, ok, lost };

[[nodiscard]] const char* to_string(TrackingStatus status);

struct TrackResult {
  TrackingStatus status = TrackingStatus::not_initialized;
  geometry::Posed X_MC = geometry::Posed::Identity();  ///< valid only when status == ok
  int matches = 0;   ///< map points matched before motion-only BA
  int inliers = 0;   ///< after
  bool keyframe = false;
  /// Tracking had failed and the pose was found again by place recognition (status is ok).
  bool relocalised = false;
  /// This frame's keyframe closed a loop: the keyframes were corrected (X_MC is the corrected pose).
  bool loop_closed = false;
  std::string message;
  /// Wall times of this call (milliseconds), for profiling; not part of the result proper.
  double tracking_ms = 0.0;  ///< search by projection, motion-only BA, keyframe decision
  double mapping_ms = 0.0;   ///< keyframe insertion, and its local BA when it runs in track()
  double ba_wait_ms = 0.0;   ///< waiting for a background local BA to finish
  /// The background local BA applied in this call (if any): its solve time in its own thread.
  double background_ba_ms = 0.0;
  double relocalisation_ms = 0.0;  ///< place recognition and PnP of a failed frame (in tracking_ms)
  double loop_ms = 0.0;            ///< loop detection and correction at a keyframe (in mapping_ms)
};

/// One frame of the camera trajectory; X_MC is re-derived from its reference keyframe, so it
/// follows the keyframes through local and global bundle adjustment.
struct TrajectoryPose {
  double timestamp_s = 0.0;
  TrackingStatus status = TrackingStatus::not_initialized;
  geometry::Posed X_MC = geometry::Posed::Identity();  ///< meaningful only when status == ok
  bool relocalised = false;  ///< found again by relocalisation after a loss
};

struct KeyframePose {
  double timestamp_s = 0.0;
  int frame_index = 0;
  geometry::Posed X_MC = geometry::Posed::Identity();
};

/// A map point for output: position, in how many keyframes it was observed, and the mean unit
/// direction from the observing cameras to it (the mean viewing direction), all in M.
struct MappedPoint {
  Eigen::Vector3d p_M = Eigen::Vector3d::Zero();
  int observations = 0;
  Eigen::Vector3d view_direction_M = Eigen::Vector3d::UnitZ();
};

struct MapperSummary {
  bool ok = false;
  std::string message;
  int frames = 0, frames_ok = 0, frames_lost = 0, keyframes = 0, points = 0;
  int keyframes_culled = 0;  ///< removed as redundant (not counted in `keyframes`)
  int frames_relocalised = 0;  ///< frames tracked again by relocalisation after a loss
  int loop_closures = 0;
  BaStatus global_ba_status = BaStatus::failed;
};

class FeatureMapper {
 public:
  /// Throws std::invalid_argument for an invalid calibration or params.
  explicit FeatureMapper(const StereoCalibration& calib, const MapperParams& params = {});
  ~FeatureMapper();
  FeatureMapper(const FeatureMapper&) = delete;
  FeatureMapper& operator=(const FeatureMapper&) = delete;

  /// Tracks one frame (made with the same calibration), in time order. Throws
  /// std::invalid_argument for a frame that validate(const Frame&) rejects.
  TrackResult track(const Frame& frame);

  /// Global bundle adjustment and a last culling; call once after the last frame.
  MapperSummary finish();

  [[nodiscard]] std::vector<TrajectoryPose> trajectory() const;
  [[nodiscard]] std::vector<KeyframePose> keyframes() const;
  /// Points seen in at least params.min_output_observations keyframes (or `min_observations`).
  [[nodiscard]] std::vector<MappedPoint> map_points(int min_observations = -1) const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace vbic::perception
