// The mission: setup, flying with the camera running, the third-person figure, and run(), which
// calls the phases in flight order. Each phase either ends in its goal state or returns the
// status that stops the run; the ground-truth metrics are computed as the data arrive.
#include "mission_phases.hpp"
#include "mission_evaluator.hpp"

namespace vbic::scenario {
namespace detail {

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
  gravity_mps2_ = world.gravity_mps2;

  render::RendererParams render_params;
  render_params.max_anisotropy = static_cast<float>(sc.camera.anisotropy);
  renderer_ = render::make_renderer(render::parse_renderer_backend(sc.camera.renderer), render_params);
  renderer_->add_mesh(mesh_, sc.target.X_WT);
  render::CameraRigParams rig;
  rig.intrinsics = geometry::PinholeIntrinsics::from_horizontal_fov(sc.camera.width, sc.camera.height, sc.camera.hfov_deg * kDeg);
  rig.baseline_m = sc.camera.baseline_m;
  rig.image_noise.sigma = sc.camera.image_noise_sigma;
  rig.seed = sc.seed;
  rig_ = std::make_unique<render::CameraRig>(*renderer_, rig);
  calibration_.intrinsics = rig.intrinsics;
  calibration_.baseline_m = sc.camera.baseline_m;
  perception::MappingSessionParams mapping;
  mapping.camera = sc.camera.mode == "stereo" ? perception::CameraKind::stereo : perception::CameraKind::rgbd;
  mapping.dense = sc.mapping.dense;
  mapping_ = std::make_unique<perception::MappingSession>(calibration_, mapping);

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
  loop.tank.initial_J = sc.gains.tank_initial_J;
  loop.tank.min_J = sc.gains.tank_min_J;
  loop.tank.max_J = sc.gains.tank_max_J;
  loop.mocap.position_noise_m = sc.noise.mocap_position_m;
  loop.mocap.attitude_noise_rad = sc.noise.mocap_attitude_rad;
  loop.mocap.latency_s = sc.noise.mocap_latency_s;
  loop.mocap.seed = sc.seed + 1;
  loop.imu.accel_bias_std = sc.noise.imu_accel_bias_mps2;
  loop.imu.gyro_bias_std = sc.noise.imu_gyro_bias_radps;
  loop.imu.seed = sc.seed + 2;
  loop.force_feedback.enabled = sc.gains.force_feedback;
  loop.force_feedback.bandwidth_hz = sc.gains.force_feedback_hz;
  loop.force_sensor.noise_std_N = sc.noise.force_sensor_noise_N;
  loop.force_sensor.bias_std_N = sc.noise.force_sensor_bias_N;
  loop.force_sensor.bandwidth_hz = sc.noise.force_sensor_bandwidth_hz;
  loop.force_sensor.seed = sc.seed + 3;
  if (!options.record_dir.empty()) {
    loop.record_dir = options.record_dir;
    recording::RecordedCamera camera;
    camera.intrinsics = rig.intrinsics;
    camera.stereo = sc.camera.mode == "stereo";
    camera.baseline_m = sc.camera.baseline_m;
    camera.X_BC = sc.camera.X_BC;
    camera.rate_hz = sc.camera.rate_hz;
    loop.record_camera = camera;
  }
  loop_ = std::make_unique<FlightLoop>(*world_, loop);
  camera_.rig = rig_.get();
  camera_.X_BC = sc.camera.X_BC;
  camera_.stereo = sc.camera.mode == "stereo";
  loop_->plant().set_camera(camera_);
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
  take_all_frame_results();
  // The scan reports its own loss (the map may simply never start); elsewhere a flight on the
  // visual state source cannot go on without poses.
  if (estimator_ && lost_in_a_row_ >= kMaxFramesWithoutPose && phase_ != Phase::scan) {
    throw VisionLost{"no camera pose for " + std::to_string(lost_in_a_row_) + " frames in a row (" + last_track_message_ + ")"};
  }
}

// The IMU's biases are measured at rest before take-off (the vehicle's state then is known), then
// the estimator integrates the IMU at every physics step and takes each camera pose when it
// arrives; the controller sees only the estimate.
void Mission::start_visual_state_source() {
  autonomy::Plant& plant = loop_->sensors();
  const double h = plant.step_s();
  ImuRestCalibration calibration(start_X_WB_.linear(), gravity_mps2_);
  for (const robot::ImuSample& sample : plant.imu_at_rest(kImuCalibrationS)) calibration.add(sample);
  const ImuBiases biases = calibration.biases();
  sim::BodyState start;
  start.X_WB = start_X_WB_;
  estimator_.emplace(start, plant.time_s());
  estimator_->set_imu_biases(biases.gyro_B, biases.accel_B);
  loop_->controller().set_state_source(
      [this, h, &plant](double t) {
        estimator_->propagate(plant.imu(), h);
        // A frame's pose is due noise.vision_latency_s after it: its tracking must be done by then.
        while (!in_flight_.empty() && in_flight_.front().time_s + sc_.noise.vision_latency_s <= t + 1e-9) {
          take_frame_result();
        }
        while (!pending_poses_.empty() && pending_poses_.front().arrives_s <= t + 1e-9) {
          (void)estimator_->correct(pending_poses_.front().measured_s, pending_poses_.front().X_WB, frame_period_s_);
          pending_poses_.pop_front();
        }
      },
      [this](double) { return std::optional<sim::BodyState>(estimator_->estimate()); });
  char line[160];
  std::snprintf(line, sizeof line, "visual state source: IMU biases measured at rest (%.4f m/s2, %.5f rad/s; residual %.4f m/s2)",
                biases.accel_B.norm(), biases.gyro_B.norm(), (biases.accel_B - loop_->plant().imu_model().accel_bias()).norm());
  say(line);
}

// Renders the cameras at the true pose and hands the frame to the mapping session, which tracks
// it while the flight goes on to the next frame; dumps frames.
void Mission::capture_frame() {
  const int k = static_cast<int>(cameras_.size());
  SimulatedPlant& plant = loop_->plant();
  const double t = plant.time_s();
  const bool dump = options_.dump_every > 0 && k % options_.dump_every == 0;
  const std::string name = io::frame_file_name(static_cast<int>(dumped_t_.size()));  // contiguous: n-th file, n-th pose
  if (camera_.stereo && camera_.stereo_left_depth != dump) {
    camera_.stereo_left_depth = dump;  // the left depth only for the dump: stereo mapping never reads it
    plant.set_camera(camera_);
  }
  perception::CameraImages images = loop_->sensors().capture();
  const geometry::Posed& X_WC = plant.last_capture_X_WC();
  if (dump) {
    io::write_rgb_png(options_.out_dir / "frames" / "colour" / name, images.colour);
    if (camera_.stereo) io::write_rgb_png(options_.out_dir / "frames" / "right" / name, images.right);
    io::write_depth_png(options_.out_dir / "frames" / "depth" / name, camera_.stereo ? plant.last_capture_left_depth() : images.depth);
    dumped_t_.push_back(t);
    dumped_X_WC_.push_back(X_WC);
  }
  cameras_.push_back({t, X_WC, believed_X_WB() * sc_.camera.X_BC, perception::TrackingStatus::not_initialized});
  FrameInFlight frame{t, phase_, std::nullopt};
  if (phase_ == Phase::rescan) frame.rescan_images = images;
  in_flight_.push_back(std::move(frame));
  mapping_->add_frame(std::move(images));
  // The earlier frames' results are due now. This frame's may wait while the flight goes on,
  // unless it can be the one that stops the flight (the loss that reaches the limit).
  while (in_flight_.size() > 1) take_frame_result();
  if (lost_in_a_row_ + 1 >= kMaxFramesWithoutPose) take_frame_result();
}

void Mission::take_frame_result() {
  const int k = mapping_->results_taken();
  FrameInFlight frame = std::move(in_flight_.front());
  in_flight_.pop_front();
  const perception::TrackResult tracked = mapping_->take_result().track;
  CameraRecord& camera = cameras_[static_cast<std::size_t>(k)];
  camera.status = tracked.status;
  if (frame.phase == Phase::rescan && tracked.status == perception::TrackingStatus::ok) {
    rescan_views_.emplace_back(std::move(*frame.rescan_images), tracked.X_MC);
  }
  if (tracked.status == perception::TrackingStatus::ok) {
    // The map frame: the first tracked camera where the robot believed it was (not the truth).
    if (!X_WM_) X_WM_ = camera.X_WC_believed;
    if (estimator_) {
      const geometry::Posed X_WB_seen = *X_WM_ * tracked.X_MC * geometry::inverse(sc_.camera.X_BC);
      pending_poses_.push_back({frame.time_s + sc_.noise.vision_latency_s, frame.time_s, X_WB_seen});
    }
  }
  // On the way to the first viewpoint the target may not be in view yet: no map is no failure.
  const bool counts = !(frame.phase == Phase::takeoff && tracked.status == perception::TrackingStatus::not_initialized);
  lost_in_a_row_ = tracked.status == perception::TrackingStatus::ok ? 0 : lost_in_a_row_ + (counts ? 1 : 0);
  last_track_message_ = tracked.message;
  if (k % 10 == 0) {
    say(std::string(to_string(frame.phase)) + ": frame " + std::to_string(k + 1) + " " + perception::to_string(tracked.status) + " (" +
        std::to_string(tracked.inliers) + " inliers)");
  }
}

void Mission::fly_ramp(const geometry::Posed& X_WD, double speed_mps, double settle_s, double force_from_N,
                       double force_to_N) {
  const SetpointRamp ramp = make_setpoint_ramp(loop_->last().X_WD, X_WD, speed_mps, 0.3, force_from_N, force_to_N);
  loop_->set_setpoint(ramp.source);
  fly(ramp.duration_s + settle_s);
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
  last_report_wall_ = wall0;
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
    failure = PhaseFailure{"tracking_lost", std::string(to_string(phase_)) + ": " + lost.message};
    report({to_string(phase_), "tracking_lost", lost.message, phase_start_s, world_->time_s()});
  }
  // What the controller was told and the energy audit, against the truth (mission_evaluator.hpp).
  const FlightAccuracy flight = evaluate_flight(log_);
  result_.metrics.energy_balance_drift_J = flight.energy_balance_drift_J;
  result_.metrics.state_position_rmse_m = flight.state_position_rmse_m;
  result_.metrics.state_attitude_rmse_deg = flight.state_attitude_rmse_deg;
  result_.metrics.camera_frames = static_cast<int>(cameras_.size());
  result_.status = failure ? failure->status : "ok";
  result_.message = failure ? failure->message : "mission complete";
  result_.metrics.sim_s = world_->time_s();
  result_.metrics.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const geometry::Posed X_WB_shown = X_WB_mid_slide_ ? *X_WB_mid_slide_ : world_->body_state().X_WB;
  std::filesystem::create_directories(options_.out_dir / "figures");
  third_person_view(X_WB_shown);
  detail::write_log_csv(options_.out_dir / "log.csv", log_);
  loop_->finish_recording();
  detail::write_metrics_json(options_.out_dir / "metrics.json", result_, sc_);
  return result_;
}

}  // namespace detail

MissionResult run_mission(const io::ScenarioFile& scenario, const MissionOptions& options) {
  if (options.out_dir.empty()) throw std::invalid_argument("run_mission: out_dir must be given");
  if (options.dump_every < 0) throw std::invalid_argument("run_mission: dump_every must be >= 0");
  if (scenario.state_source != "mocap" && scenario.state_source != "visual") {
    throw std::invalid_argument("run_mission: state_source must be 'mocap' or 'visual', got '" + scenario.state_source + "'");
  }
  // A ScenarioFile made or changed in code has not been through the file's checks: a camera at
  // 1e9 Hz or a scan at 1e-9 m/s would stall simulated time or grow the log without bound.
  io::validate(scenario);
  detail::Mission mission(scenario, options);
  return mission.run();
}

}  // namespace vbic::scenario
