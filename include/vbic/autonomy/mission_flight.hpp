#pragma once
/// \file
/// What every phase of the mission flies with (autonomy/mission.hpp): the plant, the flight
/// controller, the mapping session the camera feeds, the state source and the frames taken so
/// far. It flies for a given plant time with the camera running when it should (the scan, a
/// rescan, or all flight long on the visual state source), hands each frame to the mapping
/// session, which tracks it while the flight goes on, and feeds the tracked poses to the state
/// estimate when they are due.

#include "vbic/autonomy/flight_controller.hpp"
#include "vbic/autonomy/mission_observer.hpp"
#include "vbic/autonomy/mission_params.hpp"
#include "vbic/autonomy/mission_phase.hpp"
#include "vbic/autonomy/mission_products.hpp"
#include "vbic/autonomy/plant.hpp"
#include "vbic/autonomy/visual_inertial_estimator.hpp"
#include "vbic/control/impedance_controller.hpp"
#include "vbic/perception/mapping_session.hpp"
#include "vbic/robot/multirotor.hpp"

#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vbic::autonomy {

/// Frames in a row without a pose that stop the run: 1 s at the default 10 Hz.
inline constexpr int kMaxFramesWithoutPose = 10;

/// Thrown out of a flight on the visual state source when it has had no camera pose for
/// kMaxFramesWithoutPose frames: the controller would fly blind on the IMU alone.
struct VisionLost {
  std::string message;
};

class MissionFlight {
 public:
  /// Flies `plant` through `controller` (neither owned; both outlive this), telling `observer`.
  /// Throws std::invalid_argument for params MissionParams::validate() rejects.
  MissionFlight(const MissionParams& params, Plant& plant, FlightController& controller, MissionObserver& observer);

  [[nodiscard]] const MissionParams& params() const { return params_; }
  [[nodiscard]] const robot::MultirotorDescription& robot() const { return robot_; }
  [[nodiscard]] const control::ImpedanceGains& free_gains() const { return free_gains_; }
  [[nodiscard]] const control::ImpedanceGains& contact_gains() const { return contact_gains_; }
  [[nodiscard]] Plant& plant() { return plant_; }
  [[nodiscard]] FlightController& controller() { return controller_; }
  [[nodiscard]] perception::MappingSession& mapping() { return *mapping_; }
  [[nodiscard]] MissionObserver& observer() { return observer_; }
  [[nodiscard]] double time_s() const { return plant_.time_s(); }

  [[nodiscard]] MissionPhase phase() const { return phase_; }
  void set_phase(MissionPhase phase);

  /// Measures the IMU's biases at rest and makes the estimate the controller's state
  /// (StateSource::visual); the camera then runs all flight long.
  void start_visual_state_source();
  [[nodiscard]] bool visual() const { return estimator_.has_value(); }
  /// Restarts the camera's cadence now (the first frame is due at once).
  void restart_camera() { next_frame_s_ = plant_.time_s(); }
  [[nodiscard]] double frame_period_s() const { return frame_period_s_; }

  /// Flies for `duration_s`, taking a camera frame whenever one is due, calling `per_tick` after
  /// every control tick. Throws VisionLost (on the visual state source, outside the scan) when
  /// the camera has given no pose for kMaxFramesWithoutPose frames.
  void fly(double duration_s, const std::function<void(const ControlRecord&)>& per_tick = {});
  /// A ramp of the setpoint from where it is to X_WD (autonomy/setpoint_ramp.hpp), then `settle_s`.
  void fly_ramp(const geometry::Posed& X_WD, double speed_mps, double settle_s, double force_from_N = 0,
                double force_to_N = 0);

  /// Where the robot believes it is now: its state estimate, the last measured state, or the start.
  [[nodiscard]] geometry::Posed believed_X_WB() const;
  [[nodiscard]] const std::vector<FrameRecord>& frames() const { return frames_; }
  [[nodiscard]] int lost_in_a_row() const { return lost_in_a_row_; }
  [[nodiscard]] const std::string& last_track_message() const { return last_track_message_; }
  /// The map frame: the first tracked camera where the robot believed it was (until the map
  /// phase registers it on every frame).
  [[nodiscard]] const std::optional<geometry::Posed>& X_WM() const { return X_WM_; }
  void set_X_WM(const geometry::Posed& X_WM) { X_WM_ = X_WM; }
  /// The images and tracked poses (in M) of the rescan's frames, taken out.
  std::vector<std::pair<perception::CameraImages, geometry::Posed>> take_rescan_views();
  void keep_last_rescan_views(std::size_t from, std::size_t keep);
  [[nodiscard]] std::size_t rescan_views() const { return rescan_views_.size(); }

  void report(PhaseReport report) { observer_.on_report(report); }
  void progress(const std::string& line) { observer_.on_progress(line); }

 private:
  [[nodiscard]] bool capturing() const;
  void capture_frame();
  void take_frame_result();
  void take_all_frame_results() {
    while (!in_flight_.empty()) take_frame_result();
  }

  const MissionParams& params_;
  Plant& plant_;
  FlightController& controller_;
  MissionObserver& observer_;
  robot::MultirotorDescription robot_;
  control::ImpedanceGains free_gains_, contact_gains_;
  std::unique_ptr<perception::MappingSession> mapping_;
  MissionPhase phase_ = MissionPhase::none;

  // The visual state source (empty with motion capture): the estimator, and the camera poses on
  // their way to it (they arrive params.vision_latency_s after their frame).
  std::optional<VisualInertialEstimator> estimator_;
  struct PendingPose {
    double arrives_s, measured_s;
    geometry::Posed X_WB;
  };
  std::deque<PendingPose> pending_poses_;

  // Frames handed to the mapping session whose result has not been taken: the mapper tracks a
  // frame while the plant goes on to the next. What acting on a result needs from its capture.
  struct FrameInFlight {
    double time_s;
    MissionPhase phase;
    std::optional<perception::CameraImages> rescan_images;  // kept in the rescan, for the dense cloud
  };
  std::deque<FrameInFlight> in_flight_;
  std::vector<FrameRecord> frames_;
  std::vector<std::pair<perception::CameraImages, geometry::Posed>> rescan_views_;
  std::optional<geometry::Posed> X_WM_;
  double frame_period_s_ = 0.1;
  double next_frame_s_ = 0.0;
  int lost_in_a_row_ = 0;
  std::string last_track_message_;
  bool ticked_ = false;  // a control tick has measured the state
};

}  // namespace vbic::autonomy
