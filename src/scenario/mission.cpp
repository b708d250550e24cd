// A simulated mission: the scenario turned into what the robot is told (mission_params), the
// simulator set up as its plant, the robot's mission flown on it, and the run's outputs.
#include "mission_evaluator.hpp"
#include "mission_run.hpp"

#include "vbic/io/triangle_mesh.hpp"
#include "vbic/render/renderer_backend.hpp"
#include "vbic/scenario/plant_deviation.hpp"

#include <Eigen/Geometry>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>

namespace vbic::scenario {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
// How far the mesh's largest extent may be from the bounding box's largest side: a box drawn
// generously or tightly is within it, a mesh in other units (10³ for millimetres) far outside.
constexpr double kMaxMeshToBoxRatio = 20.0;

geometry::PinholeIntrinsics camera_intrinsics(const ScenarioFile::Camera& camera) {
  return geometry::PinholeIntrinsics::from_horizontal_fov(camera.width, camera.height, camera.hfov_deg * kDeg);
}

}  // namespace

io::TriangleMesh target_mesh(const ScenarioFile::Target& target) {
  io::TriangleMesh mesh = io::load_mesh(target.mesh);
  if (target.scale != 1.0) {
    for (Eigen::Vector3f& p : mesh.positions) p *= static_cast<float>(target.scale);  // a uniform scale keeps the normals
  }
  // A mesh in other units than the scale says (millimetres read as metres, most often) is a
  // target 1000 times too large or too small: refused before anything flies, saying so.
  Eigen::AlignedBox3f bounds;
  for (const Eigen::Vector3f& p : mesh.positions) bounds.extend(p);
  const double span_m = bounds.isEmpty() ? 0.0 : static_cast<double>(bounds.sizes().maxCoeff());
  const double box_m = target.box_size.maxCoeff();
  if (span_m > kMaxMeshToBoxRatio * box_m || span_m * kMaxMeshToBoxRatio < box_m) {
    char line[400];
    std::snprintf(line, sizeof line,
                  "target.mesh '%s' spans %.4g m (target.scale %.4g) but the bounding box the robot is told is %.4g m: "
                  "%s",
                  target.mesh.string().c_str(), span_m, target.scale, box_m,
                  span_m > box_m ? "is the mesh in millimetres or inches? Set target.scale (0.001 for millimetres, 0.0254 for inches)"
                                 : "is the mesh in units larger than metres? Set target.scale, or the box");
    throw std::invalid_argument(line);
  }
  return mesh;
}

autonomy::MissionParams mission_params(const ScenarioFile& sc) {
  autonomy::MissionParams p;
  p.vehicle.mass_kg = sc.robot.mass_kg;
  p.vehicle.tilt_deg = sc.robot.tilt_deg;
  p.vehicle.tool_length_m = sc.robot.tool_length_m;
  p.vehicle.max_thrust_N = sc.robot.max_thrust_N;
  p.gravity_mps2 = sim::WorldParams{}.gravity_mps2;
  p.X_WB_start.translation() = sc.robot.start_position_W;
  p.X_WB_start.linear() = Eigen::AngleAxisd(sc.robot.start_yaw_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.control_rate_hz = sc.gains.control_rate_hz;
  p.gains.translational_N_per_m = sc.gains.free_flight_N_per_m;
  p.gains.rotational_N_m_per_rad = sc.gains.rotational_N_m_per_rad;
  p.gains.normal_N_per_m = sc.gains.normal_N_per_m;
  p.gains.tangential_N_per_m = sc.gains.tangential_N_per_m;
  p.tank = sc.gains.tank;
  p.force_feedback = sc.gains.force_feedback;
  p.force_sensor_noise_N = sc.noise.force_sensor_noise_N;
  p.state_noise.position_m = sc.noise.mocap_position_m;
  p.state_noise.attitude_rad = sc.noise.mocap_attitude_rad;
  p.state_noise.linear_velocity_mps = sim::MotionCaptureParams{}.linear_velocity_noise_mps;
  p.state_noise.angular_velocity_radps = sim::MotionCaptureParams{}.angular_velocity_noise_radps;
  p.camera.calibration.intrinsics = camera_intrinsics(sc.camera);
  p.camera.calibration.baseline_m = sc.camera.baseline_m;
  p.camera.stereo = sc.camera.mode == perception::CameraKind::stereo;
  p.camera.X_BC = sc.camera.X_BC;
  p.camera.rate_hz = sc.camera.rate_hz;
  p.dense_cloud = sc.mapping.dense;
  p.box_centre_W = sc.target.box_centre_W;
  p.box_size = sc.target.box_size;
  p.scan = sc.scan;
  autonomy::MissionCurve& c = p.curve;
  c.spec = planning::parse_curve_spec(sc.curve.spec);
  if (c.spec.kind == "polyline") {
    std::filesystem::path path(c.spec.path);
    if (path.is_relative()) path = sc.path.parent_path() / path;
    std::ifstream in(path);
    if (!in) throw std::runtime_error("curve: cannot open polyline file '" + path.string() + "'");
    c.polyline = planning::parse_polyline_csv(in, path.string());
  }
  c.origin_W = sc.curve.origin_W;
  c.direction_W = sc.curve.direction_W;
  c.up_W = sc.curve.up_W;
  c.samples = sc.curve.samples;
  c.method = sc.curve.method;
  c.smoothing_m = sc.curve.smoothing_m;
  c.bridge_gaps_m = sc.curve.bridge_gaps_m;
  c.roll_deg = sc.curve.roll_deg;
  c.roll_free = sc.curve.roll_free;
  c.max_tilt_deg = sc.curve.max_tilt_deg;
  c.max_normal_sigma_deg = sc.curve.max_normal_sigma_deg;
  p.force_start_N = sc.force.start_N;
  p.force_end_N = sc.force.end_N;
  p.timing = sc.timing;
  p.friction = sc.target.friction;
  p.wind_gust_N = sc.noise.wind_gust_N;
  p.state_source = sc.state_source;
  p.vision_latency_s = sc.noise.vision_latency_s;
  p.validate();
  return p;
}

namespace detail {

MissionRun::MissionRun(const ScenarioFile& sc, const MissionOptions& options)
    : sc_(sc), options_(options), params_(mission_params(sc)), robot_(robot::make_tilted_hexarotor(params_.vehicle)) {
  params_.compute_threads = options.threads;
  mesh_ = target_mesh(sc.target);
  truth_ = std::make_unique<MeshGroundTruth>(mesh_, sc.target.X_WT);

  sim::WorldParams world;
  world.contact.stiffness_N_per_m = sc.target.stiffness_N_per_m;
  world.contact.damping_N_s_per_m = sc.target.damping_N_s_per_m;
  world.contact.friction_coefficient = sc.target.friction;
  world.wind.gust_force_std_N = sc.noise.wind_gust_N;
  world.wind.seed = sc.seed;
  world.gravity_mps2 = params_.gravity_mps2;
  // The build flown differs from robot_, the description the robot's code keeps (`plant:` keys).
  world.plant = draw_plant(sc, robot_);
  world_ = std::make_unique<sim::World>(robot_, world);
  world_->add_target(mesh_, sc.target.X_WT);

  render::RendererParams render_params;
  render_params.max_anisotropy = static_cast<float>(sc.camera.anisotropy);
  renderer_ = render::make_renderer(sc.camera.renderer, render_params);
  renderer_->add_mesh(mesh_, sc.target.X_WT);
  render::CameraRigParams rig;
  rig.intrinsics = params_.camera.calibration.intrinsics;
  rig.baseline_m = sc.camera.baseline_m;
  rig.image_noise.sigma = sc.camera.image_noise_sigma;
  rig.seed = sc.seed;
  rig_ = std::make_unique<render::CameraRig>(*renderer_, rig);

  sim::BodyState start;
  start.X_WB = params_.X_WB_start;
  world_->reset_robot(start, autonomy::hover_thrusts_N(params_));

  FlightLoopParams loop;
  const control::InteractionControllerParams controller = autonomy::mission_controller_params(params_);
  loop.control_rate_hz = controller.control_rate_hz;
  loop.gains = controller.gains;
  loop.tank = controller.tank;
  loop.mocap.position_noise_m = sc.noise.mocap_position_m;
  loop.mocap.attitude_noise_rad = sc.noise.mocap_attitude_rad;
  loop.mocap.latency_s = sc.noise.mocap_latency_s;
  loop.mocap.seed = sc.seed + 1;
  loop.imu.accel_bias_std = sc.noise.imu_accel_bias_mps2;
  loop.imu.gyro_bias_std = sc.noise.imu_gyro_bias_radps;
  loop.imu.seed = sc.seed + 2;
  loop.force_feedback = controller.force_feedback;
  loop.force_sensor.noise_std_N = sc.noise.force_sensor_noise_N;
  loop.force_sensor.bias_std_N = sc.noise.force_sensor_bias_N;
  loop.force_sensor.bandwidth_hz = sc.noise.force_sensor_bandwidth_hz;
  loop.force_sensor.seed = sc.seed + 3;
  if (!options.record_dir.empty()) {
    loop.record_dir = options.record_dir;
    recording::RecordedCamera camera;
    camera.intrinsics = rig.intrinsics;
    camera.stereo = params_.camera.stereo;
    camera.baseline_m = sc.camera.baseline_m;
    camera.X_BC = sc.camera.X_BC;
    camera.rate_hz = sc.camera.rate_hz;
    loop.record_camera = camera;
  }
  loop_ = std::make_unique<FlightLoop>(*world_, loop);
  if (recording::RecordingWriter* writer = loop_->recording_writer()) writer->mission(params_);  // for a replay of the whole mission
  camera_.rig = rig_.get();
  camera_.X_BC = sc.camera.X_BC;
  camera_.stereo = params_.camera.stereo;
  loop_->plant().set_camera(camera_);
  std::filesystem::create_directories(options_.out_dir);
  if (options_.dump_every > 0) {
    for (const char* sub : {"colour", "right", "depth"}) std::filesystem::create_directories(options_.out_dir / "frames" / sub);
  }
}

double MissionRun::normal_force() const {
  const sim::ContactReading& c = world_->contact();
  return c.in_contact ? c.f_W.dot(c.n_W) : 0.0;
}

void MissionRun::say(const std::string& line) const {
  if (!options_.progress) return;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
  char prefix[64];
  std::snprintf(prefix, sizeof prefix, "[%6.1f s sim, x%.1f real time] ", world_->time_s(), world_->time_s() / std::max(wall, 1e-3));
  options_.progress(prefix + line);
}

MissionResult MissionRun::run() {
  const auto wall0 = std::chrono::steady_clock::now();
  last_report_wall_ = wall0;
  autonomy::Mission mission(params_, loop_->sensors(), loop_->controller(), *this);
  const autonomy::MissionOutcome outcome = mission.run();
  // What the controller was told and the energy audit, against the truth (mission_evaluator.hpp).
  const FlightAccuracy flight = evaluate_flight(log_);
  result_.metrics.energy_balance_drift_J = flight.energy_balance_drift_J;
  result_.metrics.state_position_rmse_m = flight.state_position_rmse_m;
  result_.metrics.state_attitude_rmse_deg = flight.state_attitude_rmse_deg;
  result_.metrics.camera_frames = static_cast<int>(cameras_.size());
  result_.status = autonomy::to_string(outcome.status);
  result_.message = outcome.message;
  result_.metrics.sim_s = world_->time_s();
  result_.metrics.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const geometry::Posed X_WB_shown = X_WB_mid_slide_ ? *X_WB_mid_slide_ : world_->body_state().X_WB;
  std::filesystem::create_directories(options_.out_dir / "figures");
  third_person_view(X_WB_shown);
  write_log_csv(options_.out_dir / "log.csv", log_);
  loop_->finish_recording();
  write_metrics_json(options_.out_dir / "metrics.json", result_, sc_, world_->plant());
  return result_;
}

}  // namespace detail

MissionResult run_mission(const ScenarioFile& scenario, const MissionOptions& options) {
  if (options.out_dir.empty()) throw std::invalid_argument("run_mission: out_dir must be given");
  if (options.dump_every < 0) throw std::invalid_argument("run_mission: dump_every must be >= 0");
  if (options.threads < 0 || options.threads > 256) {
    throw std::invalid_argument("run_mission: threads must be in [0, 256], got " + std::to_string(options.threads));
  }
  // A ScenarioFile made or changed in code has not been through the file's checks: a camera at
  // 1e9 Hz or a scan at 1e-9 m/s would stall simulated time or grow the log without bound.
  validate(scenario);
  detail::MissionRun mission(scenario, options);
  return mission.run();
}

}  // namespace vbic::scenario
