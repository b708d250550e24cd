#pragma once
/// \file
/// What a mission tells whoever runs it, as it happens: every control tick, every camera frame
/// and its tracking, each phase's products and report. The runtime decides nothing on these
/// calls; an observer writes files, shows progress, or (in the simulator) sets each event beside
/// the truth (scenario/mission.hpp). Every method does nothing by default.

#include "vbic/autonomy/flight_controller.hpp"
#include "vbic/autonomy/imu_rest_calibration.hpp"
#include "vbic/autonomy/mission_phase.hpp"
#include "vbic/autonomy/mission_products.hpp"
#include "vbic/perception/camera_images.hpp"
#include "vbic/perception/feature_mapper.hpp"

#include <string>

namespace vbic::autonomy {

class MissionObserver {
 public:
  virtual ~MissionObserver() = default;

  virtual void on_phase(MissionPhase /*phase*/) {}
  /// After every control tick, in `phase`.
  virtual void on_tick(const ControlRecord& /*record*/, MissionPhase /*phase*/) {}
  /// Frame `index` is about to be taken (a simulator may choose what it renders for it).
  virtual void before_capture(int /*index*/) {}
  virtual void on_capture(int /*index*/, const FrameRecord& /*frame*/, const perception::CameraImages& /*images*/) {}
  virtual void on_tracked(int /*index*/, const perception::TrackResult& /*result*/) {}
  virtual void on_imu_calibrated(const ImuBiases& /*biases*/) {}
  virtual void on_map(const MapProducts& /*map*/) {}
  /// The dense cloud after a rescan added `added` points to it (in W).
  virtual void on_dense_extended(const geometry::PointCloud& /*dense_W*/, std::size_t /*added*/) {}
  /// The plan as far as it got (called once the curve is projected, failed or not).
  virtual void on_plan(const ContactPlan& /*plan*/) {}
  virtual void on_touch(const ContactRecord& /*touch*/) {}
  /// The approach's end: the force has risen (ContactRecord::settled says whether it settled).
  virtual void on_pressed(const ContactRecord& /*touch*/) {}
  virtual void on_report(const PhaseReport& /*report*/) {}
  /// A line of progress, e.g. every tenth frame's tracking.
  virtual void on_progress(const std::string& /*line*/) {}
};

}  // namespace vbic::autonomy
