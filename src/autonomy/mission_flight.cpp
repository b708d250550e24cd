// Flying with the camera running: frames handed to the mapping session as they are due, their
// results taken while the flight goes on, tracked poses fed to the state estimate.
#include "vbic/autonomy/mission_flight.hpp"

#include "vbic/autonomy/imu_rest_calibration.hpp"
#include "vbic/autonomy/setpoint_ramp.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace vbic::autonomy {
namespace {

// Seconds at rest before take-off in which the IMU's biases are measured (the visual state source).
constexpr double kImuCalibrationS = 2.0;

perception::MappingSessionParams mapping_params(const MissionParams& params) {
  perception::MappingSessionParams out;
  out.camera = params.camera.stereo ? perception::CameraKind::stereo : perception::CameraKind::rgbd;
  out.dense = params.dense_cloud;
  if (params.compute_threads == 1) {  // the same work in the same order, in the caller's thread
    out.max_frames_in_flight = 0;
    out.front_end.parallel_stereo_extraction = false;
    out.mapper.background_ba = false;
  }
  out.mapper.ba.num_threads = std::min(out.mapper.ba.num_threads, params.compute_threads > 0 ? params.compute_threads : 256);
  return out;
}

const MissionParams& validated(const MissionParams& params) {
  params.validate();
  return params;
}

}  // namespace

MissionFlight::MissionFlight(const MissionParams& params, Plant& plant, FlightController& controller,
                             MissionObserver& observer)
    : params_(validated(params)),
      plant_(plant),
      controller_(controller),
      observer_(observer),
      robot_(robot::make_tilted_hexarotor(params.vehicle)),
      free_gains_(free_flight_gains(robot_, params.gains)),
      contact_gains_(interaction_gains(robot_, params.gains)),
      mapping_(std::make_unique<perception::MappingSession>(params.camera.calibration, mapping_params(params))),
      frame_period_s_(1.0 / params.camera.rate_hz) {}

void MissionFlight::set_phase(MissionPhase phase) {
  phase_ = phase;
  observer_.on_phase(phase);
}

bool MissionFlight::capturing() const {
  return estimator_ || phase_ == MissionPhase::scan || phase_ == MissionPhase::rescan;
}

geometry::Posed MissionFlight::believed_X_WB() const {
  if (estimator_) return estimator_->estimate().X_WB;
  return ticked_ ? controller_.last().X_WB_measured : params_.X_WB_start;
}

// The IMU's biases are measured at rest before take-off (the vehicle's state then is known), then
// the estimator integrates the IMU at every plant period and takes each camera pose when it
// arrives; the controller sees only the estimate.
void MissionFlight::start_visual_state_source() {
  const double h = plant_.step_s();
  ImuRestCalibration calibration(params_.X_WB_start.linear(), params_.gravity_mps2);
  for (const robot::ImuSample& sample : plant_.imu_at_rest(kImuCalibrationS)) calibration.add(sample);
  const ImuBiases biases = calibration.biases();
  robot::BodyState start;
  start.X_WB = params_.X_WB_start;
  estimator_.emplace(start, plant_.time_s());
  estimator_->set_imu_biases(biases.gyro_B, biases.accel_B);
  controller_.set_state_source(
      [this, h](double t) {
        estimator_->propagate(plant_.imu(), h);
        // A frame's pose is due vision_latency_s after it: its tracking must be done by then.
        while (!in_flight_.empty() && in_flight_.front().time_s + params_.vision_latency_s <= t + 1e-9) {
          take_frame_result();
        }
        while (!pending_poses_.empty() && pending_poses_.front().arrives_s <= t + 1e-9) {
          (void)estimator_->correct(pending_poses_.front().measured_s, pending_poses_.front().X_WB, frame_period_s_);
          pending_poses_.pop_front();
        }
      },
      [this](double) { return std::optional<robot::BodyState>(estimator_->estimate()); });
  observer_.on_imu_calibrated(biases);
}

void MissionFlight::fly(double duration_s, const std::function<void(const ControlRecord&)>& per_tick) {
  const auto on_tick = [&](const ControlRecord& record) {
    ticked_ = true;
    observer_.on_tick(record, phase_);
    if (per_tick) per_tick(record);
  };
  if (!capturing()) {
    controller_.run_for(duration_s, on_tick);
    return;
  }
  // Counted in plant periods, so a remainder shorter than a period cannot stall the loop.
  const double h = plant_.step_s();
  const double end = plant_.time_s() + duration_s;
  while (std::lround((end - plant_.time_s()) / h) > 0 && lost_in_a_row_ < kMaxFramesWithoutPose) {
    if (plant_.time_s() + 0.5 * h >= next_frame_s_) {
      capture_frame();
      next_frame_s_ += frame_period_s_;
      continue;
    }
    const double chunk = std::min(end, next_frame_s_) - plant_.time_s();
    controller_.run_for(std::max(h, h * std::round(chunk / h)), on_tick);
  }
  take_all_frame_results();
  // The scan reports its own loss (the map may simply never start); elsewhere a flight on the
  // visual state source cannot go on without poses.
  if (estimator_ && lost_in_a_row_ >= kMaxFramesWithoutPose && phase_ != MissionPhase::scan) {
    throw VisionLost{"no camera pose for " + std::to_string(lost_in_a_row_) + " frames in a row (" + last_track_message_ + ")"};
  }
}

void MissionFlight::fly_ramp(const geometry::Posed& X_WD, double speed_mps, double settle_s, double force_from_N,
                             double force_to_N) {
  const SetpointRamp ramp = make_setpoint_ramp(controller_.last().X_WD, X_WD, speed_mps, 0.3, force_from_N, force_to_N);
  controller_.set_setpoint(ramp.source);
  fly(ramp.duration_s + settle_s);
}

// Takes the cameras' images and hands them to the mapping session, which tracks them while the
// flight goes on to the next frame.
void MissionFlight::capture_frame() {
  const int k = static_cast<int>(frames_.size());
  observer_.before_capture(k);
  perception::CameraImages images = plant_.capture();
  FrameRecord frame{plant_.time_s(), phase_, believed_X_WB() * params_.camera.X_BC, perception::TrackingStatus::not_initialized};
  observer_.on_capture(k, frame, images);
  frames_.push_back(frame);
  FrameInFlight in_flight{frame.time_s, phase_, std::nullopt};
  if (phase_ == MissionPhase::rescan) in_flight.rescan_images = images;
  in_flight_.push_back(std::move(in_flight));
  mapping_->add_frame(std::move(images));
  // The earlier frames' results are due now. This frame's may wait while the flight goes on,
  // unless it can be the one that stops the flight (the loss that reaches the limit).
  while (in_flight_.size() > 1) take_frame_result();
  if (lost_in_a_row_ + 1 >= kMaxFramesWithoutPose) take_frame_result();
}

void MissionFlight::take_frame_result() {
  const int k = mapping_->results_taken();
  FrameInFlight frame = std::move(in_flight_.front());
  in_flight_.pop_front();
  const perception::TrackResult tracked = mapping_->take_result().track;
  FrameRecord& record = frames_[static_cast<std::size_t>(k)];
  record.status = tracked.status;
  observer_.on_tracked(k, tracked);
  const bool ok = tracked.status == perception::TrackingStatus::ok;
  if (frame.phase == MissionPhase::rescan && ok) rescan_views_.emplace_back(std::move(*frame.rescan_images), tracked.X_MC);
  if (ok) {
    if (!X_WM_) X_WM_ = record.X_WC_believed;
    if (estimator_) {
      const geometry::Posed X_WB_seen = *X_WM_ * tracked.X_MC * geometry::inverse(params_.camera.X_BC);
      pending_poses_.push_back({frame.time_s + params_.vision_latency_s, frame.time_s, X_WB_seen});
    }
  }
  // On the way to the first viewpoint the target may not be in view yet: no map is no failure.
  const bool counts = !(frame.phase == MissionPhase::takeoff && tracked.status == perception::TrackingStatus::not_initialized);
  lost_in_a_row_ = ok ? 0 : lost_in_a_row_ + (counts ? 1 : 0);
  last_track_message_ = tracked.message;
  if (k % 10 == 0) {
    progress(std::string(to_string(frame.phase)) + ": frame " + std::to_string(k + 1) + " " + perception::to_string(tracked.status) +
             " (" + std::to_string(tracked.inliers) + " inliers)");
  }
}

std::vector<std::pair<perception::CameraImages, geometry::Posed>> MissionFlight::take_rescan_views() {
  return std::exchange(rescan_views_, {});
}

void MissionFlight::keep_last_rescan_views(std::size_t from, std::size_t keep) {
  if (rescan_views_.size() > from + keep) {
    rescan_views_.erase(rescan_views_.begin() + static_cast<std::ptrdiff_t>(from),
                        rescan_views_.end() - static_cast<std::ptrdiff_t>(keep));
  }
}

}  // namespace vbic::autonomy
