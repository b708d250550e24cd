#pragma once
/// \file
/// One scan's mapping, images in and a map out: the front end (ORB features, stereo or depth),
/// the FeatureMapper and the dense cloud of its keyframes, in one object that owns what they
/// share. It keeps the keyframes' dense points (computed when a frame becomes a keyframe), so a
/// caller no longer keeps its own copy of the keyframe images.
///
/// Frames may be processed in a worker thread while the caller goes on (renders the next frame,
/// steps a simulation, reads the next file): add_frame() queues a frame and returns at once,
/// take_result() hands the results back in frame order, waiting for the next one if it is not
/// done. The worker runs the same calls in the same order as the caller would, so the results
/// are the same whatever the timing (and the same as with `max_frames_in_flight = 0`, which
/// does all the work inside add_frame()).
///
///     MappingSession session(calib, params);
///     for (...) { session.add_frame(images); ...; const TrackResult r = session.take_result(); }
///     const MapperSummary summary = session.finish();
///     const geometry::PointCloud dense_M = session.dense_cloud_M();
///
/// One caller thread; every call but add_frame() and take_result() needs every result taken.
#include "vbic/geometry/point_cloud.hpp"
#include "vbic/io/image.hpp"
#include "vbic/perception/camera_images.hpp"
#include "vbic/perception/camera_kind.hpp"
#include "vbic/perception/dense_cloud.hpp"
#include "vbic/perception/feature_mapper.hpp"
#include "vbic/perception/front_end.hpp"
#include "vbic/perception/stereo_calibration.hpp"

#include <memory>

namespace vbic::perception {

struct MappingSessionParams {
  CameraKind camera = CameraKind::stereo;
  FrontEndParams front_end;
  MapperParams mapper;
  /// Keep each keyframe's dense points (stereo matching or depth, in its camera frame) for
  /// dense_cloud_M(). Keyframes made after finish() are not added.
  bool dense = false;
  DenseCloudParams dense_cloud;
  /// Frames queued for the worker thread at most (add_frame() waits beyond); 0 processes each
  /// frame inside add_frame(), in the caller's thread.
  int max_frames_in_flight = 2;
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

/// A frame's tracking result, and what its processing cost in the thread that ran it.
struct SessionFrameResult {
  TrackResult track;
  double front_end_ms = 0.0;  ///< features (and stereo matching of them), make_*_frame
  double dense_ms = 0.0;      ///< a keyframe's dense points (0 for other frames)
};

class MappingSession {
 public:
  /// Throws std::invalid_argument for an invalid calibration (stereo needs a baseline) or params.
  MappingSession(const StereoCalibration& calib, const MappingSessionParams& params);
  ~MappingSession();
  MappingSession(const MappingSession&) = delete;
  MappingSession& operator=(const MappingSession&) = delete;

  /// Queues a frame (time order) and returns its index, from 0. The images must match the
  /// calibration and the camera kind: std::invalid_argument here for a missing image or a wrong
  /// size; any other error of the frame's processing is thrown by the take_result() of its index.
  int add_frame(CameraImages images);
  /// The result of the oldest frame whose result was not taken yet, waiting for it.
  /// Throws std::logic_error when every result has been taken.
  SessionFrameResult take_result();
  [[nodiscard]] int frames_added() const;
  [[nodiscard]] int results_taken() const;

  /// Global bundle adjustment (FeatureMapper::finish()). The calls below read the map; they
  /// throw std::logic_error while a frame's result has not been taken.
  MapperSummary finish();
  [[nodiscard]] std::vector<TrajectoryPose> trajectory() const;
  [[nodiscard]] std::vector<KeyframePose> keyframes() const;
  [[nodiscard]] std::vector<MappedPoint> map_points(int min_observations = -1) const;
  /// The keyframes' dense points fused at their current poses, in M (DenseCloudBuilder), with
  /// min_views lowered to 1 when there are fewer than two keyframes. Empty unless params.dense.
  [[nodiscard]] geometry::PointCloud dense_cloud_M() const;
  /// The dense points of one frame's images, in its camera frame, with this session's
  /// calibration and dense-cloud params (stereo_points_C or depth_points_C).
  [[nodiscard]] std::vector<Eigen::Vector3d> dense_points_C(const CameraImages& images) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vbic::perception
