#pragma once
// What the mission's phases share: the Mission class (one run, phase by phase, in flight order)
// and its helpers. Private to src/scenario; the phases live in mission.cpp (setup, flying, the
// camera, the run), mission_scan.cpp (take-off, scan, map, dense cloud), mission_plan.cpp
// (projection, rescan of holes) and mission_contact.cpp (approach, slide, retreat).
#include "mission_log.hpp"
#include "vbic/scenario/mission.hpp"
#include "vbic/io/frame_folder.hpp"
#include "vbic/io/image.hpp"
#include "vbic/io/triangle_mesh.hpp"
#include "vbic/io/point_cloud_io.hpp"
#include "vbic/perception/dense_cloud.hpp"
#include "vbic/perception/front_end.hpp"
#include "vbic/perception/map_output.hpp"
#include "vbic/perception/mapping_session.hpp"
#include "vbic/planning/curve_plane.hpp"
#include "vbic/planning/curve_projection.hpp"
#include "vbic/planning/curve_sampling.hpp"
#include "vbic/planning/curve_spec.hpp"
#include "vbic/planning/directed_projection.hpp"
#include "vbic/planning/footpoint_gaps.hpp"
#include "vbic/planning/footpoint_smoothing.hpp"
#include "vbic/planning/interaction_trajectory.hpp"
#include "vbic/planning/projection_table.hpp"
#include "vbic/render/camera_rig.hpp"
#include "vbic/render/renderer_backend.hpp"
#include "vbic/autonomy/contact_attitude.hpp"
#include "vbic/autonomy/default_gains.hpp"
#include "vbic/autonomy/imu_rest_calibration.hpp"
#include "vbic/autonomy/interaction_setpoint.hpp"
#include "vbic/scenario/mesh_ground_truth.hpp"
#include "vbic/scenario/mission_evaluation.hpp"
#include "vbic/scenario/robot_model.hpp"
#include "vbic/autonomy/scan_path.hpp"
#include "vbic/autonomy/setpoint_ramp.hpp"
#include "vbic/autonomy/visual_inertial_estimator.hpp"
#include "vbic/sim/imu.hpp"
#include "vbic/io/atomic_file.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace vbic::scenario::detail {

// What the robot runs, from the autonomy module.
using autonomy::free_flight_gains;
using autonomy::GainChoice;
using autonomy::ImuBiases;
using autonomy::ImuRestCalibration;
using autonomy::interaction_gains;
using autonomy::interaction_setpoint_source;
using autonomy::make_press_ramp;
using autonomy::make_setpoint_ramp;
using autonomy::normal_stiffness_N_per_m;
using autonomy::plan_scan;
using autonomy::ScanParams;
using autonomy::ScanPlan;
using autonomy::SetpointRamp;
using autonomy::VisualInertialEstimator;

constexpr double kDeg = std::numbers::pi / 180.0;

// Why a phase stopped the run.
struct PhaseFailure {
  std::string status;
  std::string message;
};

// Thrown out of a flight when the visual state source has had no camera pose for too long:
// the controller would fly blind on the IMU alone.
struct VisionLost {
  std::string message;
};

// The approach (mission_contact.cpp): the standoff it starts from, the zone before the mapped
// surface that it crosses at the touch speed, how far beyond it looks for the surface, the
// force that tells a touch (well above a force sensor's noise, far below f_d), and how long
// the force must stay within 5 % of f_d before the slide (at most kMaxSettleS after the rise).
constexpr double kStandoffM = 0.15;
constexpr double kTouchZoneM = 0.02;
constexpr double kOvertravelM = 0.03;
constexpr double kTouchForceN = 0.2;
// The share of f_d pressed at once on the touch: the tool meets the surface at the touch speed
// and rebounds (a lightly damped contact); pressing from nothing would let it bounce off.
constexpr double kTouchPreload = 0.25;
constexpr double kSettledS = 0.3;
// The force is judged on its mean over this window, as a force/torque sensor's reading is filtered.
constexpr double kForceWindowS = 0.05;
constexpr double kMaxSettleS = 3.0;
// The plan's wrench envelope (autonomy/contact_attitude.hpp): a path whose worst-case rotor
// margin falls below kMinRotorMarginN anywhere is infeasible; the nominal attitude is kept where
// it has kComfortRotorMarginN; declared wind gusts count as kWindSigmas σ in any direction.
constexpr double kMinRotorMarginN = 0.25;
constexpr double kComfortRotorMarginN = 2.0;  // the bundled missions' least is 2.15 N (blade)
constexpr double kWindSigmas = 3.0;

// Seconds at rest before take-off in which the IMU's biases are measured (state_source visual).
constexpr double kImuCalibrationS = 2.0;
// Frames in a row without a pose that stop the run: 1 s at the default 10 Hz.
constexpr int kMaxFramesWithoutPose = 10;
class Mission {
 public:
  Mission(const io::ScenarioFile& scenario, const MissionOptions& options);
  MissionResult run();

 private:
  std::optional<PhaseFailure> takeoff_and_scan();
  std::optional<PhaseFailure> build_map();
  void build_dense_cloud();
  std::optional<PhaseFailure> plan();
  [[nodiscard]] autonomy::ContactAttitudePlan plan_attitude(const std::vector<double>& theta,
                                                            const std::vector<planning::Footpoint>& footpoints,
                                                            const std::function<double(double)>& f_d) const;
  void write_envelope_table(const std::vector<double>& theta, const std::vector<planning::Footpoint>& footpoints,
                            const autonomy::ContactAttitudePlan& attitude) const;
  std::optional<PhaseFailure> rescan_holes();
  std::optional<PhaseFailure> approach();
  std::optional<PhaseFailure> slide();
  std::optional<PhaseFailure> retreat();
  void third_person_view(const geometry::Posed& X_WB) const;

  void fly(double duration_s, const std::function<void(const LoopSample&)>& per_tick = {});
  void capture_frame();
  // Takes the oldest frame result from the mapping session (waiting for it) and acts on it.
  void take_frame_result();
  void take_all_frame_results() {
    while (!in_flight_.empty()) take_frame_result();
  }
  void start_visual_state_source();
  /// The camera runs during the scan; with the visual state source it runs all flight long,
  /// since the controller's state depends on it.
  [[nodiscard]] bool capturing() const { return estimator_ || phase_ == Phase::scan || phase_ == Phase::rescan; }
  /// Where the robot believes it is now: its state estimate, or the start before any.
  [[nodiscard]] geometry::Posed believed_X_WB() const {
    if (estimator_) return estimator_->estimate().X_WB;
    return log_.empty() ? start_X_WB_ : loop_->last().X_WB_measured;
  }
  void fly_ramp(const geometry::Posed& X_WD, double speed_mps, double settle_s, double force_from_N = 0,
                double force_to_N = 0);
  void say(const std::string& line) const {
    if (!options_.progress) return;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
    char prefix[64];
    std::snprintf(prefix, sizeof prefix, "[%6.1f s sim, x%.1f real time] ", world_->time_s(), world_->time_s() / std::max(wall, 1e-3));
    options_.progress(prefix + line);
  }
  [[nodiscard]] double normal_force() const;
  // Adds a phase's report, with the wall-clock time spent since the previous one.
  void report(PhaseReport phase) {
    const auto now = std::chrono::steady_clock::now();
    phase.wall_s = std::chrono::duration<double>(now - last_report_wall_).count();
    last_report_wall_ = now;
    result_.phases.push_back(std::move(phase));
  }
  [[nodiscard]] bool touched() const;
  [[nodiscard]] std::size_t force_window_rows() const;

  const io::ScenarioFile& sc_;
  MissionOptions options_;
  robot::MultirotorDescription robot_;
  io::TriangleMesh mesh_;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<render::Renderer> renderer_;
  std::unique_ptr<render::CameraRig> rig_;
  perception::StereoCalibration calibration_;
  std::unique_ptr<perception::MappingSession> mapping_;
  std::unique_ptr<FlightLoop> loop_;
  SimulatedCamera camera_;    // what the plant renders at each capture
  double gravity_mps2_ = 9.81;  // as the robot knows it (the rest calibration)
  std::unique_ptr<MeshGroundTruth> truth_;
  control::ImpedanceGains free_gains_, contact_gains_;
  // The visual state source (empty with motion capture): the estimator, and the camera poses
  // on their way to it (they arrive noise.vision_latency_s after their frame).
  std::optional<VisualInertialEstimator> estimator_;
  struct PendingPose {
    double arrives_s, measured_s;
    geometry::Posed X_WB;
  };
  std::deque<PendingPose> pending_poses_;

  Phase phase_ = Phase::none;
  std::vector<LogRow> log_;
  std::vector<CameraRecord> cameras_;
  std::optional<geometry::Posed> X_WM_;  // the map frame: the first tracked camera, from the state estimate
  // Frames handed to the mapping session whose result has not been taken: the mapper tracks a
  // frame while the next one renders. What acting on a result needs from its capture time.
  struct FrameInFlight {
    double time_s;
    Phase phase;
    std::optional<perception::CameraImages> rescan_images;  // kept in the rescan, for the dense cloud
  };
  std::deque<FrameInFlight> in_flight_;
  // Frames taken while looking again at the curve's holes, with their tracked poses.
  std::vector<std::pair<perception::CameraImages, geometry::Posed>> rescan_views_;
  // Where the surface is expected under each run of failed footpoints (from its ok neighbours'
  // depth along the ray): what rescan_holes() looks at. Empty when nothing is worth a look.
  std::vector<Eigen::Vector3d> hole_points_W_;
  bool rescanned_ = false;
  // Camera frames during the scan.
  geometry::Posed start_X_WB_ = geometry::Posed::Identity();
  double frame_period_s_ = 0.1;
  double next_frame_s_ = 0.0;
  int lost_in_a_row_ = 0;
  std::string last_track_message_;
  std::vector<double> dumped_t_;                   // frames written with --dump-every
  std::vector<geometry::Posed> dumped_X_WC_;
  geometry::PointCloud map_W_;    // the sparse feature map, in W
  geometry::PointCloud dense_W_;  // the dense cloud from the keyframes, in W (empty without)
  std::optional<planning::InteractionTrajectory> trajectory_;
  std::optional<geometry::Posed> X_WB_mid_slide_;
  double touch_s_ = NAN;              // when the force sensor first felt the surface
  std::size_t touch_log_index_ = 0;   // its row in log_
  double surface_shift_m_ = 0;        // where the touch found the surface (believed), along the first normal, from the map's
  MissionResult result_;
  std::chrono::steady_clock::time_point wall_start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_report_wall_ = wall_start_;
};

}  // namespace vbic::scenario::detail
