// The mission's phases, in flight order. Each phase either ends in its goal state or returns
// the status that stops the run; the ground-truth metrics are computed as the data arrive.
#include "vbic/scenario/mission.hpp"

#include "mission_log.hpp"
#include "vbic/io/frame_folder.hpp"
#include "vbic/io/image.hpp"
#include "vbic/io/triangle_mesh.hpp"
#include "vbic/io/point_cloud_io.hpp"
#include "vbic/perception/dense_cloud.hpp"
#include "vbic/perception/front_end.hpp"
#include "vbic/perception/map_output.hpp"
#include "vbic/planning/curve_plane.hpp"
#include "vbic/planning/curve_sampling.hpp"
#include "vbic/planning/curve_spec.hpp"
#include "vbic/planning/directed_projection.hpp"
#include "vbic/planning/footpoint_smoothing.hpp"
#include "vbic/planning/interaction_trajectory.hpp"
#include "vbic/planning/projection_table.hpp"
#include "vbic/render/camera_rig.hpp"
#include "vbic/render/renderer_backend.hpp"
#include "vbic/scenario/default_gains.hpp"
#include "vbic/scenario/imu_rest_calibration.hpp"
#include "vbic/scenario/mesh_ground_truth.hpp"
#include "vbic/scenario/robot_model.hpp"
#include "vbic/scenario/scan_path.hpp"
#include "vbic/scenario/visual_inertial_estimator.hpp"
#include "vbic/sim/imu.hpp"
#include "vbic/io/atomic_file.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <stdexcept>

namespace vbic::scenario {
namespace {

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

// Seconds at rest before take-off in which the IMU's biases are measured (state_source visual).
constexpr double kImuCalibrationS = 2.0;
// Frames in a row without a pose that stop the run: 1 s at the default 10 Hz.
constexpr int kMaxFramesWithoutPose = 10;

// Fills runs of failed footpoints no longer than `max_gap_m` (chord between their ok neighbours)
// by interpolating the neighbours' depth along the ray and their normals; a gap at an end or a
// longer one stays failed. Returns how many were filled. Off (0) by default: a scenario opts in.
int bridge_gaps(const std::vector<Eigen::Vector3d>& starts, const Eigen::Vector3d& direction,
                std::vector<planning::Footpoint>& footpoints, double max_gap_m) {
  if (max_gap_m <= 0) return 0;
  const Eigen::Vector3d d = direction.normalized();
  int filled = 0;
  for (std::size_t k = 0; k < footpoints.size(); ++k) {
    if (footpoints[k].ok() || k == 0 || !footpoints[k - 1].ok()) continue;
    std::size_t end = k;
    while (end < footpoints.size() && !footpoints[end].ok()) ++end;
    if (end == footpoints.size()) break;
    const planning::Footpoint& a = footpoints[k - 1];
    const planning::Footpoint& b = footpoints[end];
    if ((b.p_WF - a.p_WF).norm() > max_gap_m) continue;
    const double depth_a = (a.p_WF - starts[k - 1]).dot(d), depth_b = (b.p_WF - starts[end]).dot(d);
    for (std::size_t j = k; j < end; ++j) {
      const double w = double(j - (k - 1)) / double(end - (k - 1));
      planning::Footpoint f = a;
      f.p_WF = starts[j] + ((1 - w) * depth_a + w * depth_b) * d;
      f.n_WF = ((1 - w) * a.n_WF + w * b.n_WF).normalized();
      f.ray_parameter = NAN;
      footpoints[j] = f;
      ++filled;
    }
    k = end;
  }
  return filled;
}

class Mission {
 public:
  Mission(const io::ScenarioFile& scenario, const MissionOptions& options);
  MissionResult run();

 private:
  std::optional<PhaseFailure> takeoff_and_scan();
  std::optional<PhaseFailure> build_map();
  void build_dense_cloud();
  std::optional<PhaseFailure> plan();
  std::optional<PhaseFailure> rescan_holes();
  std::optional<PhaseFailure> approach();
  std::optional<PhaseFailure> slide();
  std::optional<PhaseFailure> retreat();
  void third_person_view(const geometry::Posed& X_WB) const;

  void fly(double duration_s, const std::function<void(const LoopSample&)>& per_tick = {});
  void capture_frame();
  void start_visual_state_source();
  /// The camera runs during the scan; with the visual state source it runs all flight long,
  /// since the controller's state depends on it.
  [[nodiscard]] bool capturing() const { return estimator_ || phase_ == "scan" || phase_ == "rescan"; }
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

  const io::ScenarioFile& sc_;
  MissionOptions options_;
  robot::MultirotorDescription robot_;
  io::TriangleMesh mesh_;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<render::Renderer> renderer_;
  std::unique_ptr<render::CameraRig> rig_;
  perception::StereoCalibration calibration_;
  std::unique_ptr<perception::FeatureMapper> mapper_;
  std::unique_ptr<FlightLoop> loop_;
  std::unique_ptr<MeshGroundTruth> truth_;
  control::ImpedanceGains free_gains_, contact_gains_;
  // The visual state source (empty with motion capture): IMU, estimator, and the camera poses
  // on their way to it (they arrive noise.vision_latency_s after their frame).
  std::optional<sim::Imu> imu_;
  std::optional<VisualInertialEstimator> estimator_;
  struct PendingPose {
    double arrives_s, measured_s;
    geometry::Posed X_WB;
  };
  std::deque<PendingPose> pending_poses_;

  std::string phase_;
  std::vector<detail::LogRow> log_;
  std::vector<detail::CameraRecord> cameras_;
  std::optional<geometry::Posed> X_WM_;  // the map frame: the first tracked camera, from the state estimate
  struct KeyframeImages {
    io::RgbImage left, right;  // stereo
    io::DepthImage depth;      // RGB-D
  };
  std::map<int, KeyframeImages> keyframe_images_;  // by frame index, for the dense cloud
  // Frames taken while looking again at the curve's holes, with their tracked poses.
  std::vector<std::pair<KeyframeImages, geometry::Posed>> rescan_views_;
  // Where the surface is expected under each run of failed footpoints (from its ok neighbours'
  // depth along the ray): what rescan_holes() looks at. Empty when nothing is worth a look.
  std::vector<Eigen::Vector3d> hole_points_W_;
  bool rescanned_ = false;
  // Camera frames during the scan.
  geometry::Posed start_X_WB_ = geometry::Posed::Identity();
  double frame_period_s_ = 0.1;
  double next_frame_s_ = 0.0;
  int lost_in_a_row_ = 0;
  bool map_built_ = false;
  std::string last_track_message_;
  std::vector<double> dumped_t_;                   // frames written with --dump-every
  std::vector<geometry::Posed> dumped_X_WC_;
  geometry::PointCloud map_W_;    // the sparse feature map, in W
  geometry::PointCloud dense_W_;  // the dense cloud from the keyframes, in W (empty without)
  std::optional<planning::InteractionTrajectory> trajectory_;
  std::optional<geometry::Posed> X_WB_mid_slide_;
  MissionResult result_;
  std::chrono::steady_clock::time_point wall_start_ = std::chrono::steady_clock::now();
};

Mission::Mission(const io::ScenarioFile& sc, const MissionOptions& options) : sc_(sc), options_(options) {
  robot::TiltedHexarotorParams hex;
  hex.mass_kg = sc.robot.mass_kg;
  hex.tilt_deg = sc.robot.tilt_deg;
  hex.tool_length_m = sc.robot.tool_length_m;
  hex.max_thrust_N = sc.robot.max_thrust_N;
  robot_ = robot::make_tilted_hexarotor(hex);

  mesh_ = io::load_mesh(sc.target.mesh);
  truth_ = std::make_unique<MeshGroundTruth>(mesh_, sc.target.X_WT);

  sim::WorldParams world;
  world.contact.stiffness_N_per_m = sc.target.stiffness_N_per_m;
  world.contact.damping_N_s_per_m = sc.target.damping_N_s_per_m;
  world.contact.friction_coefficient = sc.target.friction;
  world.wind.gust_force_std_N = sc.noise.wind_gust_N;
  world.wind.seed = sc.seed;
  world_ = std::make_unique<sim::World>(robot_, world);
  world_->add_target(mesh_, sc.target.X_WT);

  renderer_ = render::make_renderer(render::parse_renderer_backend(sc.camera.renderer), render::RendererParams{});
  renderer_->add_mesh(mesh_, sc.target.X_WT);
  render::CameraRigParams rig;
  rig.intrinsics = geometry::PinholeIntrinsics::from_horizontal_fov(sc.camera.width, sc.camera.height, sc.camera.hfov_deg * kDeg);
  rig.baseline_m = sc.camera.baseline_m;
  rig.image_noise.sigma = sc.camera.image_noise_sigma;
  rig.seed = sc.seed;
  rig_ = std::make_unique<render::CameraRig>(*renderer_, rig);
  calibration_.intrinsics = rig.intrinsics;
  calibration_.baseline_m = sc.camera.baseline_m;
  mapper_ = std::make_unique<perception::FeatureMapper>(calibration_);

  GainChoice choice;
  choice.translational_N_per_m = sc.gains.free_flight_N_per_m;
  choice.rotational_N_m_per_rad = sc.gains.rotational_N_m_per_rad;
  choice.normal_N_per_m = sc.gains.normal_N_per_m;
  choice.tangential_N_per_m = sc.gains.tangential_N_per_m;
  free_gains_ = free_flight_gains(robot_, choice);
  contact_gains_ = interaction_gains(robot_, choice);

  sim::BodyState start;
  start.X_WB.translation() = sc.robot.start_position_W;
  start.X_WB.linear() = Eigen::AngleAxisd(sc.robot.start_yaw_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  geometry::Wrenchd W_g = geometry::Wrenchd::Zero();
  W_g[5] = robot_.mass_kg * world.gravity_mps2;
  world_->reset_robot(start, Eigen::MatrixXd(robot::wrench_map(robot_)).fullPivLu().solve(W_g));
  start_X_WB_ = start.X_WB;

  FlightLoopParams loop;
  loop.control_rate_hz = sc.gains.control_rate_hz;
  loop.gains = free_gains_;
  loop.mocap.position_noise_m = sc.noise.mocap_position_m;
  loop.mocap.attitude_noise_rad = sc.noise.mocap_attitude_rad;
  loop.mocap.latency_s = sc.noise.mocap_latency_s;
  loop.mocap.seed = sc.seed + 1;
  loop_ = std::make_unique<FlightLoop>(*world_, loop);
  frame_period_s_ = 1.0 / sc.camera.rate_hz;
  std::filesystem::create_directories(options_.out_dir);
  if (options_.dump_every > 0) {
    for (const char* sub : {"colour", "right", "depth"}) std::filesystem::create_directories(options_.out_dir / "frames" / sub);
  }
}

double Mission::normal_force() const {
  const sim::ContactReading& c = world_->contact();
  return c.in_contact ? c.f_W.dot(c.n_W) : 0.0;
}

// Flies for `duration_s`, taking a camera frame whenever one is due (capturing()).
void Mission::fly(double duration_s, const std::function<void(const LoopSample&)>& per_tick) {
  const auto on_tick = [&](const LoopSample& s) {
    log_.push_back({s, phase_, normal_force()});
    if (per_tick) per_tick(s);
  };
  if (!capturing()) {
    loop_->run_for(duration_s, on_tick);
    return;
  }
  // Counted in physics steps, so a remainder shorter than a step cannot stall the loop.
  const double h = world_->step_s();
  const double end = world_->time_s() + duration_s;
  while (std::lround((end - world_->time_s()) / h) > 0 && lost_in_a_row_ < kMaxFramesWithoutPose) {
    if (world_->time_s() + 0.5 * h >= next_frame_s_) {
      capture_frame();
      next_frame_s_ += frame_period_s_;
      continue;
    }
    const double chunk = std::min(end, next_frame_s_) - world_->time_s();
    loop_->run_for(std::max(h, h * std::round(chunk / h)), on_tick);
  }
  // The scan reports its own loss (the map may simply never start); elsewhere a flight on the
  // visual state source cannot go on without poses.
  if (estimator_ && lost_in_a_row_ >= kMaxFramesWithoutPose && phase_ != "scan") {
    throw VisionLost{"no camera pose for " + std::to_string(lost_in_a_row_) + " frames in a row (" + last_track_message_ + ")"};
  }
}

// The IMU's biases are measured at rest before take-off (the vehicle's state then is known), then
// the estimator integrates the IMU at every physics step and takes each camera pose when it
// arrives; the controller sees only the estimate.
void Mission::start_visual_state_source() {
  sim::ImuParams imu;
  imu.accel_bias_std = sc_.noise.imu_accel_bias_mps2;
  imu.gyro_bias_std = sc_.noise.imu_gyro_bias_radps;
  imu.seed = sc_.seed + 2;
  imu_.emplace(imu);
  const double h = world_->step_s();
  const sim::BodyState at_rest = world_->body_state();
  ImuRestCalibration calibration(start_X_WB_.linear(), imu.gravity_mps2);
  const long samples = std::lround(kImuCalibrationS / h);
  for (long k = 0; k < samples; ++k) calibration.add(imu_->measure(world_->time_s() + (k - samples) * h, at_rest, h));
  const ImuBiases biases = calibration.biases();
  sim::BodyState start;
  start.X_WB = start_X_WB_;
  estimator_.emplace(start, world_->time_s());
  estimator_->set_imu_biases(biases.gyro_B, biases.accel_B);
  loop_->set_state_source(
      [this, h](double t, const sim::BodyState& truth) {
        estimator_->propagate(imu_->measure(t, truth, h), h);
        while (!pending_poses_.empty() && pending_poses_.front().arrives_s <= t + 1e-9) {
          (void)estimator_->correct(pending_poses_.front().measured_s, pending_poses_.front().X_WB, frame_period_s_);
          pending_poses_.pop_front();
        }
      },
      [this](double) { return std::optional<sim::BodyState>(estimator_->estimate()); });
  char line[160];
  std::snprintf(line, sizeof line, "visual state source: IMU biases measured at rest (%.4f m/s2, %.5f rad/s; residual %.4f m/s2)",
                biases.accel_B.norm(), biases.gyro_B.norm(), (biases.accel_B - imu_->accel_bias()).norm());
  say(line);
}

// Renders the cameras at the true pose and tracks the frame; keeps the keyframes' images for
// the dense cloud and dumps frames.
void Mission::capture_frame() {
  const int k = static_cast<int>(cameras_.size());
  const geometry::Posed X_WC = world_->body_state().X_WB * sc_.camera.X_BC;
  const double t = world_->time_s();
  const bool dump = options_.dump_every > 0 && k % options_.dump_every == 0;
  const std::string name = io::frame_file_name(static_cast<int>(dumped_t_.size()));  // contiguous: n-th file, n-th pose
  perception::Frame frame;
  KeyframeImages kept;
  if (sc_.camera.mode == "stereo") {
    render::StereoFrame images = rig_->render_stereo(X_WC);
    frame = perception::make_stereo_frame(images.left, images.right, calibration_, {}, t);
    if (dump) {
      io::write_rgb_png(options_.out_dir / "frames" / "colour" / name, images.left);
      io::write_rgb_png(options_.out_dir / "frames" / "right" / name, images.right);
      io::write_depth_png(options_.out_dir / "frames" / "depth" / name, images.left_depth);
    }
    kept.left = std::move(images.left);
    kept.right = std::move(images.right);
  } else {
    render::RgbdFrame images = rig_->render_rgbd(X_WC);
    frame = perception::make_rgbd_frame(images.colour, images.depth, calibration_, {}, t);
    if (dump) {
      io::write_rgb_png(options_.out_dir / "frames" / "colour" / name, images.colour);
      io::write_depth_png(options_.out_dir / "frames" / "depth" / name, images.depth);
    }
    kept.depth = std::move(images.depth);
  }
  if (dump) {
    dumped_t_.push_back(t);
    dumped_X_WC_.push_back(X_WC);
  }
  const perception::TrackResult tracked = mapper_->track(frame);
  cameras_.push_back({t, X_WC, tracked.status});
  if (phase_ == "rescan" && tracked.status == perception::TrackingStatus::ok) {
    rescan_views_.emplace_back(std::move(kept), tracked.X_MC);
  } else if (tracked.keyframe && sc_.mapping.dense && !map_built_) {
    keyframe_images_.emplace(k, std::move(kept));
  }
  if (tracked.status == perception::TrackingStatus::ok) {
    // The map frame: the first tracked camera where the robot believes it is (not the truth).
    if (!X_WM_) X_WM_ = believed_X_WB() * sc_.camera.X_BC;
    if (estimator_) {
      const geometry::Posed X_WB_seen = *X_WM_ * tracked.X_MC * geometry::inverse(sc_.camera.X_BC);
      pending_poses_.push_back({t + sc_.noise.vision_latency_s, t, X_WB_seen});
    }
  }
  // On the way to the first viewpoint the target may not be in view yet: no map is no failure.
  const bool counts = !(phase_ == "takeoff" && tracked.status == perception::TrackingStatus::not_initialized);
  lost_in_a_row_ = tracked.status == perception::TrackingStatus::ok ? 0 : lost_in_a_row_ + (counts ? 1 : 0);
  last_track_message_ = tracked.message;
  if (k % 10 == 0) {
    say(phase_ + ": frame " + std::to_string(k + 1) + " " + perception::to_string(tracked.status) + " (" +
        std::to_string(tracked.inliers) + " inliers)");
  }
}

void Mission::fly_ramp(const geometry::Posed& X_WD, double speed_mps, double settle_s, double force_from_N,
                       double force_to_N) {
  const SetpointRamp ramp = make_setpoint_ramp(loop_->last().X_WD, X_WD, speed_mps, 0.3, force_from_N, force_to_N);
  loop_->set_setpoint(ramp.source);
  fly(ramp.duration_s + settle_s);
}

std::optional<PhaseFailure> Mission::takeoff_and_scan() {
  ScanParams params;
  params.standoff_m = sc_.scan.standoff_m;
  params.arc_deg = sc_.scan.arc_deg;
  params.passes = sc_.scan.passes;
  params.speed_mps = sc_.scan.speed_mps;
  const ScanPlan plan = plan_scan(sc_.target.box_centre_W, sc_.target.box_size, sc_.robot.start_position_W,
                                  sc_.camera.X_BC, robot_.tool.X_BE, params);
  phase_ = "takeoff";
  if (sc_.state_source == "visual") {
    start_visual_state_source();
    next_frame_s_ = world_->time_s();
  }
  fly(0.05);  // the first motion-capture samples arrive
  fly_ramp(plan.X_WB.front() * robot_.tool.X_BE, sc_.scan.speed_mps, 2.0);
  result_.phases.push_back({"takeoff", "ok", "at the first viewpoint", 0, world_->time_s()});

  phase_ = "scan";
  const double t0 = world_->time_s();
  loop_->set_setpoint(plan.source);
  if (!estimator_) next_frame_s_ = world_->time_s();  // else the camera keeps its cadence
  say("scan: " + std::to_string(static_cast<int>(std::ceil(plan.duration_s / frame_period_s_)) + 1) + " frames over " +
      std::to_string(static_cast<int>(plan.duration_s)) + " s");
  fly(plan.duration_s + 1e-3);
  if (lost_in_a_row_ >= 10) {
    result_.phases.push_back({"scan", "tracking_lost", last_track_message_, t0, world_->time_s()});
    return PhaseFailure{"tracking_lost", "scan: no pose for 10 frames in a row (" + last_track_message_ + ")"};
  }
  if (!dumped_t_.empty()) {  // the frame folder's pose list and calibration, as vbic render writes them
    io::write_tum_poses(options_.out_dir / "frames" / "poses.txt", dumped_t_, dumped_X_WC_);
    io::write_camera_yaml(options_.out_dir / "frames" / "camera.yaml",
                          {calibration_.intrinsics, sc_.camera.mode == "stereo" ? sc_.camera.baseline_m : 0.0, 1000.0,
                           sc_.camera.mode});
  }
  result_.phases.push_back({"scan", "ok", std::to_string(cameras_.size()) + " frames", t0, world_->time_s()});
  return std::nullopt;
}

std::optional<PhaseFailure> Mission::build_map() {
  phase_ = "mapping";
  map_built_ = true;
  const double t0 = world_->time_s();
  const perception::MapperSummary summary = mapper_->finish();
  MissionMetrics& m = result_.metrics;
  m.frames = summary.frames;
  m.frames_lost = summary.frames_lost;
  m.keyframes = summary.keyframes;
  if (!summary.ok || !X_WM_) {
    result_.phases.push_back({"mapping", "mapping_failed", summary.message, t0, t0});
    return PhaseFailure{"mapping_failed", "global bundle adjustment: " + summary.message};
  }
  // Camera trajectory against the truth, in W through the map's anchor (no alignment).
  const std::vector<perception::TrajectoryPose> estimated = mapper_->trajectory();
  double sum_sq = 0;
  int n = 0;
  std::vector<double> t_true, t_est;
  std::vector<geometry::Posed> X_true, X_est;
  for (std::size_t k = 0; k < cameras_.size(); ++k) {
    t_true.push_back(cameras_[k].time_s);
    X_true.push_back(cameras_[k].X_WC_true);
    if (k < estimated.size() && estimated[k].status == perception::TrackingStatus::ok) {
      const geometry::Posed X_WC = *X_WM_ * estimated[k].X_MC;
      sum_sq += (X_WC.translation() - cameras_[k].X_WC_true.translation()).squaredNorm();
      ++n;
      t_est.push_back(estimated[k].timestamp_s);
      X_est.push_back(X_WC);
    }
  }
  m.ate_rmse_m = n ? std::sqrt(sum_sq / n) : NAN;
  io::write_tum_poses(options_.out_dir / "trajectory_true.txt", t_true, X_true);
  io::write_tum_poses(options_.out_dir / "trajectory_estimated.txt", t_est, X_est);

  std::vector<perception::MappedPoint> points = mapper_->map_points();
  std::vector<double> errors;
  for (perception::MappedPoint& p : points) {
    p.p_M = *X_WM_ * p.p_M;  // written in W, where the curve is given
    p.view_direction_M = X_WM_->linear() * p.view_direction_M;
    map_W_.points.push_back(p.p_M);
    errors.push_back(truth_->closest(p.p_M).distance_m);
  }
  perception::write_map_ply(options_.out_dir / "map.ply", points);
  m.map_points = static_cast<int>(points.size());
  if (sc_.mapping.dense) build_dense_cloud();
  if (!errors.empty()) {
    std::vector<double> sorted = errors;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
    m.map_median_err_m = sorted[sorted.size() / 2];
    m.map_within_1cm = static_cast<double>(std::count_if(errors.begin(), errors.end(), [](double e) { return e <= 0.01; })) /
                       static_cast<double>(errors.size());
  }
  char line[200];
  std::snprintf(line, sizeof line, "%d points, %d keyframes; ATE %.1f mm, map median error %.1f mm; dense %d points, %.1f mm",
                m.map_points, m.keyframes, 1e3 * m.ate_rmse_m, 1e3 * m.map_median_err_m, m.dense_points,
                1e3 * m.dense_median_err_m);
  result_.phases.push_back({"mapping", "ok", line, t0, world_->time_s()});
  say(std::string("mapping: ") + line);
  return std::nullopt;
}

// Stereo (or depth) points of every keyframe at its bundle-adjusted pose, fused in voxels: the
// sparse feature map clusters on the texture's marks and leaves holes, which this fills.
void Mission::build_dense_cloud() {
  perception::DenseCloudParams params;
  const std::vector<perception::KeyframePose> keyframes = mapper_->keyframes();
  if (keyframes.size() < 2) params.min_views = 1;
  perception::DenseCloudBuilder builder(params);
  for (const perception::KeyframePose& kf : keyframes) {
    const auto it = keyframe_images_.find(kf.frame_index);
    if (it == keyframe_images_.end()) continue;
    const KeyframeImages& images = it->second;
    builder.add(sc_.camera.mode == "stereo" ? perception::stereo_points_C(images.left, images.right, calibration_, params)
                                            : perception::depth_points_C(images.depth, calibration_, params),
                kf.X_MC);
  }
  const geometry::PointCloud dense_M = builder.build();
  geometry::PointCloud dense_W;
  dense_W.points.reserve(dense_M.size());
  std::vector<double> errors;
  for (const Eigen::Vector3d& p : dense_M.points) {
    dense_W.points.push_back(*X_WM_ * p);
    errors.push_back(truth_->closest(dense_W.points.back()).distance_m);
  }
  keyframe_images_.clear();
  if (!dense_W.empty()) io::write_point_cloud_ply(options_.out_dir / "dense.ply", dense_W);
  MissionMetrics& m = result_.metrics;
  m.dense_points = static_cast<int>(dense_W.size());
  if (!errors.empty()) {
    std::nth_element(errors.begin(), errors.begin() + static_cast<long>(errors.size() / 2), errors.end());
    m.dense_median_err_m = errors[errors.size() / 2];
  }
  dense_W_ = std::move(dense_W);
}

std::optional<PhaseFailure> Mission::plan() {
  phase_ = "plan";
  const double t0 = world_->time_s();
  const planning::CurvePlane plane = planning::make_curve_plane(sc_.curve.origin_W, sc_.curve.direction_W, sc_.curve.up_W);
  const planning::CurveSpec spec = planning::parse_curve_spec(sc_.curve.spec);
  std::vector<Eigen::Vector2d> polyline;
  if (spec.kind == "polyline") {
    std::filesystem::path p(spec.path);
    if (p.is_relative()) p = sc_.path.parent_path() / p;
    std::ifstream in(p);
    if (!in) throw std::runtime_error("curve: cannot open polyline file '" + p.string() + "'");
    polyline = planning::parse_polyline_csv(in, p.string());
  }
  const std::unique_ptr<planning::Curve> curve = planning::make_curve(spec, polyline);
  const std::vector<planning::CurveSample> samples = planning::sample_by_count(*curve, sc_.curve.samples);
  if (map_W_.size() < 50) {
    result_.phases.push_back({"plan", "too_few_map_points", std::to_string(map_W_.size()) + " map points", t0, t0});
    return PhaseFailure{"too_few_map_points", "the map has " + std::to_string(map_W_.size()) + " points"};
  }
  planning::ProjectionParams params;
  params.method = planning::parse_projection_method(sc_.curve.method);
  // The feature map first: its points are bundle-adjusted, its normals the better ones
  // (measured: 0.5° against 1–10° from the dense cloud's stereo bumps). The dense cloud only
  // fills the rays that fall into the feature map's holes.
  const planning::DirectedProjector projector(map_W_, plane.direction, params);
  std::optional<planning::DirectedProjector> dense;
  if (dense_W_.size() >= 50) dense.emplace(dense_W_, plane.direction, params);
  std::vector<double> theta;
  std::vector<Eigen::Vector3d> starts;
  std::vector<planning::Footpoint> footpoints;
  int filled = 0;
  for (const planning::CurveSample& s : samples) {
    theta.push_back(s.theta);
    starts.push_back(plane.to_world(s.xy));
    planning::Footpoint f = projector.project(starts.back());
    if (f.status != planning::FootpointStatus::ok && dense) {
      planning::Footpoint g = dense->project(starts.back());
      if (g.status == planning::FootpointStatus::ok) {
        f = g;
        ++filled;
      }
    }
    footpoints.push_back(f);
  }
  io::write_file_atomically(options_.out_dir / "projected.csv",
                            [&](std::ostream& out) { planning::write_projection_table(out, theta, starts, footpoints); });
  const auto raw_ok = std::count_if(footpoints.begin(), footpoints.end(), [](const planning::Footpoint& f) { return f.ok(); });
  const int bridged = bridge_gaps(starts, plane.direction, footpoints, sc_.curve.bridge_gaps_m);
  // What the trajectory follows: the footpoints smoothed along the path (the raw projection is
  // in projected.csv); the metrics measure these against the true mesh.
  footpoints = planning::smooth_along_path(starts, plane.direction, footpoints, sc_.curve.smoothing_m, curve->is_closed());
  MissionMetrics& m = result_.metrics;
  double sum_sq = 0, sum_angle = 0;
  int ok = 0;
  std::optional<std::size_t> first_bad;
  for (std::size_t k = 0; k < footpoints.size(); ++k) {
    const planning::Footpoint& f = footpoints[k];
    if (f.status != planning::FootpointStatus::ok) {
      if (!first_bad) first_bad = k;
      continue;
    }
    const ClosestPoint c = truth_->closest(f.p_WF);
    sum_sq += c.distance_m * c.distance_m;
    sum_angle += std::acos(std::clamp(f.n_WF.dot(c.n_W), -1.0, 1.0)) / kDeg;
    ++ok;
  }
  m.ok_fraction = static_cast<double>(raw_ok) / static_cast<double>(footpoints.size());  // of the projection itself
  m.footpoints_from_dense = filled;
  m.footpoints_bridged = bridged;
  m.footpoint_rmse_m = ok ? std::sqrt(sum_sq / ok) : NAN;
  m.normal_mean_err_deg = ok ? sum_angle / ok : NAN;
  hole_points_W_.clear();
  if (first_bad && ok > 0 && sc_.mapping.dense) {
    // One point per run of misses and holes (the statuses that more views can change), at the
    // depth of the nearest ok footpoints along the ray. Edges, grazing rays and a curve off the
    // target are not holes to look into.
    const Eigen::Vector3d d = plane.direction.normalized();
    const auto missing = [&](std::size_t k) {
      return footpoints[k].status == planning::FootpointStatus::miss || footpoints[k].status == planning::FootpointStatus::hole;
    };
    const std::size_t n = footpoints.size();
    bool only_holes = true;
    for (std::size_t k = 0; k < n; ++k) only_holes &= footpoints[k].ok() || missing(k);
    for (std::size_t k = 0; only_holes && k < n; ++k) {
      if (!missing(k) || (k > 0 && missing(k - 1))) continue;
      std::size_t end = k;
      while (end < n && missing(end)) ++end;
      double depth_sum = 0;
      int depths = 0;
      for (const std::size_t j : {k > 0 ? k - 1 : n, end < n ? end : n}) {
        if (j < n && footpoints[j].ok()) {
          depth_sum += (footpoints[j].p_WF - starts[j]).dot(d);
          ++depths;
        }
      }
      if (depths == 0) continue;  // a run at the open curve's end: no neighbour to go by
      hole_points_W_.push_back(starts[(k + end) / 2] + depth_sum / depths * d);
    }
    if (hole_points_W_.size() > 3) hole_points_W_.clear();  // scattered failures: not a few holes
  }
  if (first_bad) {
    const std::string why = "footpoint " + std::to_string(*first_bad) + " is " +
                            std::string(planning::to_string(footpoints[*first_bad].status)) + " (" + std::to_string(ok) + "/" +
                            std::to_string(footpoints.size()) + " ok)";
    result_.phases.push_back({"plan", "footpoint_not_ok", why, t0, t0});
    return PhaseFailure{"footpoint_not_ok", why};
  }
  const double f0 = sc_.force.start_N, f1 = sc_.force.end_N;
  const double th0 = theta.front(), th1 = theta.back();
  planning::InteractionParams ip;
  ip.stiffness_x_N_per_m = sc_.gains.normal_N_per_m;
  ip.timing.speed_mps = sc_.timing.slide_speed_mps;
  ip.timing.max_accel_mps2 = sc_.timing.max_accel_mps2;
  trajectory_.emplace(theta, footpoints,
                      [=](double th) { return th1 > th0 ? f0 + (f1 - f0) * (th - th0) / (th1 - th0) : f0; },
                      planning::constant_profile(sc_.curve.roll_deg * kDeg), ip);
  char line[200];
  std::snprintf(line, sizeof line,
                "%zu footpoints ok (%d from the dense cloud, %d bridged), RMS error %.1f mm, normals %.1f deg; slide %.1f s",
                footpoints.size(), filled, bridged, 1e3 * m.footpoint_rmse_m, m.normal_mean_err_deg, trajectory_->duration());
  result_.phases.push_back({"plan", "ok", line, t0, t0});
  say(std::string("plan: ") + line);
  return std::nullopt;
}

// A closer look at each hole the curve fell into: the vehicle flies level to face it along the
// projection direction at 60 % of the scan's standoff, holds for a second while the camera
// tracks, and the dense points of those frames (at their tracked poses) join the dense cloud.
std::optional<PhaseFailure> Mission::rescan_holes() {
  phase_ = "rescan";
  rescanned_ = true;
  const double t0 = world_->time_s();
  const Eigen::Vector3d n = planning::make_curve_plane(sc_.curve.origin_W, sc_.curve.direction_W, sc_.curve.up_W).direction;
  // The camera looks along x_B with the body level: along the projection direction's
  // horizontal part, or (a direction near vertical) the way the vehicle faces now.
  Eigen::Vector3d look(n.x(), n.y(), 0.0);
  if (look.norm() < 0.3) look = world_->body_state().X_WB.linear().col(0).cwiseProduct(Eigen::Vector3d(1, 1, 0));
  if (look.norm() < 1e-6) look = Eigen::Vector3d::UnitX();
  look.normalize();
  const Eigen::Matrix3d R_WB = Eigen::AngleAxisd(std::atan2(look.y(), look.x()), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double standoff = 0.6 * sc_.scan.standoff_m;
  for (const Eigen::Vector3d& p : hole_points_W_) {
    // The camera (mounted at X_BC) faces p from `standoff` away.
    const Eigen::Vector3d p_WC = p - standoff * look;
    const geometry::Posed X_WB = geometry::make_pose(R_WB, Eigen::Vector3d(p_WC - R_WB * sc_.camera.X_BC.translation()));
    const std::size_t before = rescan_views_.size();
    fly_ramp(X_WB * robot_.tool.X_BE, sc_.scan.speed_mps, 1.0);
    // Only the views from the second spent at the viewpoint; those on the way add little.
    const std::size_t keep = static_cast<std::size_t>(std::ceil(sc_.camera.rate_hz));
    if (rescan_views_.size() > before + keep) {
      rescan_views_.erase(rescan_views_.begin() + static_cast<std::ptrdiff_t>(before),
                          rescan_views_.end() - static_cast<std::ptrdiff_t>(keep));
    }
    if (lost_in_a_row_ >= kMaxFramesWithoutPose) break;
  }
  perception::DenseCloudParams params;
  perception::DenseCloudBuilder builder(params);
  for (const auto& [images, X_MC] : rescan_views_) {
    builder.add(sc_.camera.mode == "stereo" ? perception::stereo_points_C(images.left, images.right, calibration_, params)
                                            : perception::depth_points_C(images.depth, calibration_, params),
                X_MC);
  }
  const geometry::PointCloud added_M = builder.build();
  for (const Eigen::Vector3d& p : added_M.points) dense_W_.points.push_back(*X_WM_ * p);
  result_.metrics.dense_points = static_cast<int>(dense_W_.size());
  if (!added_M.empty()) io::write_point_cloud_ply(options_.out_dir / "dense.ply", dense_W_);  // what the planner uses
  const std::size_t frames = rescan_views_.size();
  rescan_views_.clear();
  char line[160];
  std::snprintf(line, sizeof line, "%zu hole(s) looked at from %.2f m: %zu frames used, %zu dense points added",
                hole_points_W_.size(), standoff, frames, added_M.size());
  result_.phases.push_back({"rescan", added_M.empty() ? "nothing_seen" : "ok", line, t0, world_->time_s()});
  say(std::string("rescan: ") + line);
  return std::nullopt;
}

std::optional<PhaseFailure> Mission::approach() {
  phase_ = "approach";
  const double t0 = world_->time_s();
  const planning::DesiredState first = trajectory_->at(0.0);
  geometry::Posed standoff = first.X_WD;
  standoff.translation() = first.p_WF + 0.15 * first.n_W;  // 15 cm out along the normal, no offset
  fly_ramp(standoff, sc_.scan.speed_mps, 2.0);
  if (!loop_->set_gains(contact_gains_)) {
    result_.phases.push_back({"approach", "tank_empty", "cannot pay for the interaction gains", t0, world_->time_s()});
    return PhaseFailure{"tank_empty", "the tank cannot pay for switching to the interaction gains"};
  }
  phase_ = "contact";
  fly_ramp(first.X_WD, sc_.timing.approach_speed_mps, 2.0, 0.0, first.f_d);
  int touching = 0, ticks = 0;
  const std::size_t from = log_.size() > 200 ? log_.size() - 100 : 0;  // the last 0.5 s at 200 Hz
  for (std::size_t k = from; k < log_.size(); ++k, ++ticks) touching += log_[k].sample.in_contact;
  if (touching < ticks) {
    const std::string why = "in contact " + std::to_string(touching) + " of the last " + std::to_string(ticks) + " ticks";
    result_.phases.push_back({"approach", "no_contact", why, t0, world_->time_s()});
    return PhaseFailure{"no_contact", "approach: the tool did not settle on the first footpoint (" + why + ")"};
  }
  char line[96];
  std::snprintf(line, sizeof line, "pressing %.2f N (f_d %.2f N)", normal_force(), first.f_d);
  result_.phases.push_back({"approach", "ok", line, t0, world_->time_s()});
  say(std::string("approach: ") + line);
  return std::nullopt;
}

std::optional<PhaseFailure> Mission::slide() {
  phase_ = "slide";
  const double t0 = world_->time_s();
  const planning::InteractionTrajectory& traj = *trajectory_;
  loop_->set_setpoint([&traj](double tau) {
    const planning::DesiredState d = traj.at(tau);
    SetpointSample s;
    s.X_WD = d.X_WD;
    const Eigen::Matrix3d R_DW = d.X_WD.linear().transpose();
    s.V_D << R_DW * d.V_WD_W.head<3>(), R_DW * d.V_WD_W.tail<3>();  // W-frame twist to D's body twist
    s.desired_force_N = d.f_d;
    return s;
  });
  double force_sq = 0, path_sq = 0, tank_min = INFINITY;
  int ticks = 0, contact = 0, out_of_contact = 0;
  std::optional<PhaseFailure> failure;
  const double limit_s = 2.0 * traj.duration() + 10.0;  // the tank may slow the setpoint
  while (loop_->trajectory_time_s() < traj.duration() && world_->time_s() - t0 < limit_s && !failure) {
    fly(0.05, [&](const LoopSample& s) {
      const planning::DesiredState d = traj.at(s.trajectory_time_s);
      ++ticks;
      contact += s.in_contact;
      out_of_contact = s.in_contact ? 0 : out_of_contact + 1;
      const double error = log_.back().normal_force_N - d.f_d;
      force_sq += error * error;
      Eigen::Vector3d e = s.X_WE.translation() - d.p_WF;
      e -= e.dot(d.n_W) * d.n_W;
      path_sq += e.squaredNorm();
      tank_min = std::min(tank_min, s.tank_J);
      if (!X_WB_mid_slide_ && s.trajectory_time_s >= 0.5 * traj.duration()) X_WB_mid_slide_ = s.X_WB;
      if (out_of_contact > 0.25 * sc_.gains.control_rate_hz && !failure) {
        failure = PhaseFailure{"contact_lost", "slide: out of contact for 0.25 s at θ-time " + std::to_string(s.trajectory_time_s)};
      }
    });
  }
  MissionMetrics& m = result_.metrics;
  m.force_rmse_N = ticks ? std::sqrt(force_sq / ticks) : NAN;
  m.path_rmse_m = ticks ? std::sqrt(path_sq / ticks) : NAN;
  m.contact_fraction = ticks ? static_cast<double>(contact) / ticks : NAN;
  m.tank_min_J = tank_min;
  if (!failure && loop_->trajectory_time_s() < traj.duration()) {
    failure = PhaseFailure{"slide_timeout", "the tank slowed the slide beyond twice its duration"};
  }
  char line[160];
  std::snprintf(line, sizeof line, "force RMS error %.3f N, path RMS error %.1f mm, contact %.1f %%, tank min %.1f J",
                m.force_rmse_N, 1e3 * m.path_rmse_m, 100 * m.contact_fraction, m.tank_min_J);
  result_.phases.push_back({"slide", failure ? failure->status : "ok", failure ? failure->message : line, t0, world_->time_s()});
  say(std::string("slide: ") + line);
  return failure;
}

std::optional<PhaseFailure> Mission::retreat() {
  phase_ = "retreat";
  const double t0 = world_->time_s();
  const planning::DesiredState last = trajectory_->at(trajectory_->duration());
  geometry::Posed away = last.X_WD;
  away.translation() = last.p_WF + 0.3 * last.n_W;
  fly_ramp(away, sc_.timing.approach_speed_mps * 2, 1.0, last.f_d, 0.0);
  const bool switched = loop_->set_gains(free_gains_);
  fly(1.0);
  result_.phases.push_back({"retreat", "ok", switched ? "clear of the surface" : "clear (kept the interaction gains)", t0,
                            world_->time_s()});
  return std::nullopt;
}

// The vehicle seen from behind and beside its tool, looking at the tip (the paper's Fig. 6a).
void Mission::third_person_view(const geometry::Posed& X_WB) const {
  render::RendererParams params;
  params.background_rgb = Eigen::Vector3f(0.92f, 0.94f, 0.97f);
  const std::unique_ptr<render::Renderer> renderer =
      render::make_renderer(render::parse_renderer_backend(sc_.camera.renderer), params);
  renderer->add_mesh(mesh_, sc_.target.X_WT);
  for (const io::TriangleMesh& part : make_robot_model(robot_)) renderer->add_mesh(part, X_WB);
  const Eigen::Vector3d p_WE = (X_WB * robot_.tool.X_BE).translation();
  const Eigen::Vector3d back = -(X_WB.linear() * Eigen::Vector3d::UnitX());
  const Eigen::Vector3d side = X_WB.linear() * Eigen::Vector3d::UnitY();
  const Eigen::Vector3d p_WC = p_WE + 1.4 * back + 0.9 * side + Eigen::Vector3d(0, 0, 0.6);
  const geometry::PinholeIntrinsics K = geometry::PinholeIntrinsics::from_horizontal_fov(960, 720, 55 * kDeg);
  const render::RenderedView view =
      renderer->render(K, geometry::look_at_camera_pose(p_WC, 0.5 * (p_WE + X_WB.translation())));
  io::write_rgb_png(options_.out_dir / "figures" / "third_person.png", view.colour);
}

MissionResult Mission::run() {
  const auto wall0 = std::chrono::steady_clock::now();
  std::optional<PhaseFailure> failure;
  double phase_start_s = world_->time_s();
  try {
    failure = takeoff_and_scan();
    phase_start_s = world_->time_s();
    if (!failure) failure = build_map();
    if (!failure) failure = plan();
    if (failure && failure->status == "footpoint_not_ok" && !hole_points_W_.empty() && !rescanned_) {
      phase_start_s = world_->time_s();
      failure = rescan_holes();
      if (!failure) failure = plan();
    }
    phase_start_s = world_->time_s();
    if (!failure) failure = approach();
    phase_start_s = world_->time_s();
    if (!failure) failure = slide();
    phase_start_s = world_->time_s();
    if (!failure) failure = retreat();
  } catch (const VisionLost& lost) {
    failure = PhaseFailure{"tracking_lost", phase_ + ": " + lost.message};
    result_.phases.push_back({phase_, "tracking_lost", lost.message, phase_start_s, world_->time_s()});
  }
  // What the controller was told against the truth, at every control tick.
  double position_sq = 0, attitude_sq = 0;
  for (const detail::LogRow& row : log_) {
    const geometry::Posed e = geometry::inverse(row.sample.X_WB) * row.sample.X_WB_measured;
    position_sq += (row.sample.X_WB_measured.translation() - row.sample.X_WB.translation()).squaredNorm();
    attitude_sq += std::pow(Eigen::AngleAxisd(e.linear()).angle() / kDeg, 2);
  }
  if (!log_.empty()) {
    result_.metrics.state_position_rmse_m = std::sqrt(position_sq / static_cast<double>(log_.size()));
    result_.metrics.state_attitude_rmse_deg = std::sqrt(attitude_sq / static_cast<double>(log_.size()));
  }
  result_.metrics.camera_frames = static_cast<int>(cameras_.size());
  result_.status = failure ? failure->status : "ok";
  result_.message = failure ? failure->message : "mission complete";
  result_.metrics.sim_s = world_->time_s();
  result_.metrics.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const geometry::Posed X_WB_shown = X_WB_mid_slide_ ? *X_WB_mid_slide_ : world_->body_state().X_WB;
  std::filesystem::create_directories(options_.out_dir / "figures");
  third_person_view(X_WB_shown);
  detail::write_log_csv(options_.out_dir / "log.csv", log_);
  detail::write_metrics_json(options_.out_dir / "metrics.json", result_, sc_);
  return result_;
}

}  // namespace

MissionResult run_mission(const io::ScenarioFile& scenario, const MissionOptions& options) {
  if (options.out_dir.empty()) throw std::invalid_argument("run_mission: out_dir must be given");
  if (options.dump_every < 0) throw std::invalid_argument("run_mission: dump_every must be >= 0");
  if (scenario.state_source != "mocap" && scenario.state_source != "visual") {
    throw std::invalid_argument("run_mission: state_source must be 'mocap' or 'visual', got '" + scenario.state_source + "'");
  }
  Mission mission(scenario, options);
  return mission.run();
}

}  // namespace vbic::scenario
