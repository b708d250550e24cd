// Take-off and scan, the feature map against the truth, and the dense cloud of the keyframes.
#include "mission_phases.hpp"
#include "mission_evaluator.hpp"

#include "vbic/geometry/pose_mean.hpp"

namespace vbic::scenario::detail {

std::optional<PhaseFailure> Mission::takeoff_and_scan() {
  ScanParams params;
  params.standoff_m = sc_.scan.standoff_m;
  params.arc_deg = sc_.scan.arc_deg;
  params.passes = sc_.scan.passes;
  params.speed_mps = sc_.scan.speed_mps;
  const ScanPlan plan = plan_scan(sc_.target.box_centre_W, sc_.target.box_size, sc_.robot.start_position_W,
                                  sc_.camera.X_BC, robot_.tool.X_BE, params);
  phase_ = Phase::takeoff;
  if (sc_.state_source == "visual") {
    start_visual_state_source();
    next_frame_s_ = world_->time_s();
  }
  fly(0.05);  // the first motion-capture samples arrive
  fly_ramp(plan.X_WB.front() * robot_.tool.X_BE, sc_.scan.speed_mps, 2.0);
  report({"takeoff", "ok", "at the first viewpoint", 0, world_->time_s()});

  phase_ = Phase::scan;
  const double t0 = world_->time_s();
  loop_->set_setpoint(plan.source);
  if (!estimator_) next_frame_s_ = world_->time_s();  // else the camera keeps its cadence
  say("scan: " + std::to_string(static_cast<int>(std::ceil(plan.duration_s / frame_period_s_)) + 1) + " frames over " +
      std::to_string(static_cast<int>(plan.duration_s)) + " s");
  fly(plan.duration_s + 1e-3);
  if (lost_in_a_row_ >= 10) {
    report({"scan", "tracking_lost", last_track_message_, t0, world_->time_s()});
    return PhaseFailure{"tracking_lost", "scan: no pose for 10 frames in a row (" + last_track_message_ + ")"};
  }
  if (!dumped_t_.empty()) {  // the frame folder's pose list and calibration, as vbic render writes them
    io::write_tum_poses(options_.out_dir / "frames" / "poses.txt", dumped_t_, dumped_X_WC_);
    io::write_camera_yaml(options_.out_dir / "frames" / "camera.yaml",
                          {calibration_.intrinsics, sc_.camera.mode == "stereo" ? sc_.camera.baseline_m : 0.0, 1000.0,
                           sc_.camera.mode});
  }
  report({"scan", "ok", std::to_string(cameras_.size()) + " frames", t0, world_->time_s()});
  return std::nullopt;
}

std::optional<PhaseFailure> Mission::build_map() {
  phase_ = Phase::mapping;
  const double t0 = world_->time_s();
  const perception::MapperSummary summary = mapping_->finish();
  MissionMetrics& m = result_.metrics;
  m.frames = summary.frames;
  m.frames_lost = summary.frames_lost;
  m.keyframes = summary.keyframes;
  if (!summary.ok || !X_WM_) {
    report({"mapping", "mapping_failed", summary.message, t0, t0});
    return PhaseFailure{"mapping_failed", "global bundle adjustment: " + summary.message};
  }
  const std::vector<perception::TrajectoryPose> estimated = mapping_->trajectory();
  // The map frame in W. Flown on motion capture, it is registered on every tracked scan frame,
  // as the mean of X_WC_believed · X_MC⁻¹: anchored on the first frame alone, the motion
  // capture's 1 mrad of attitude noise tilted a map 1.2 m away by about a millimetre. Flown on
  // vision it stays where the estimate put the first camera, since the estimate has been
  // corrected in that frame all along.
  if (!estimator_) {
    std::vector<geometry::Posed> X_WM_samples;
    for (std::size_t k = 0; k < cameras_.size() && k < estimated.size(); ++k) {
      if (estimated[k].status != perception::TrackingStatus::ok) continue;
      X_WM_samples.push_back(cameras_[k].X_WC_believed * geometry::inverse(estimated[k].X_MC));
    }
    if (!X_WM_samples.empty()) X_WM_ = geometry::chordal_mean(X_WM_samples);
  }
  // Camera trajectory against the truth (mission_evaluator.hpp).
  const CameraAccuracy cameras = evaluate_cameras(cameras_, estimated, *X_WM_);
  m.ate_rmse_m = cameras.ate_rmse_m;
  io::write_tum_poses(options_.out_dir / "trajectory_true.txt", cameras.t_true, cameras.X_WC_true);
  io::write_tum_poses(options_.out_dir / "trajectory_estimated.txt", cameras.t_estimated, cameras.X_WC_estimated);

  std::vector<perception::MappedPoint> points = mapping_->map_points();
  for (perception::MappedPoint& p : points) {
    p.p_M = *X_WM_ * p.p_M;  // written in W, where the curve is given
    p.view_direction_M = X_WM_->linear() * p.view_direction_M;
    map_W_.points.push_back(p.p_M);
  }
  perception::write_map_ply(options_.out_dir / "map.ply", points, "world frame W (z up)");
  m.map_points = static_cast<int>(points.size());
  if (sc_.mapping.dense) build_dense_cloud();
  if (!map_W_.empty()) {
    const CloudAccuracy accuracy = evaluate_cloud(map_W_.points, *truth_);
    m.map_median_err_m = accuracy.median_m;
    m.map_within_1cm = accuracy.within_1cm;
  }
  char line[200];
  std::snprintf(line, sizeof line, "%d points, %d keyframes; ATE %.1f mm, map median error %.1f mm; dense %d points, %.1f mm",
                m.map_points, m.keyframes, 1e3 * m.ate_rmse_m, 1e3 * m.map_median_err_m, m.dense_points,
                1e3 * m.dense_median_err_m);
  report({"mapping", "ok", line, t0, world_->time_s()});
  say(std::string("mapping: ") + line);
  return std::nullopt;
}

// Stereo (or depth) points of every keyframe at its bundle-adjusted pose, fused in voxels: the
// sparse feature map clusters on the texture's marks and leaves holes, which this fills.
void Mission::build_dense_cloud() {
  const geometry::PointCloud dense_M = mapping_->dense_cloud_M();
  geometry::PointCloud dense_W;
  dense_W.points.reserve(dense_M.size());
  for (const Eigen::Vector3d& p : dense_M.points) dense_W.points.push_back(*X_WM_ * p);
  if (!dense_W.empty()) io::write_point_cloud_ply(options_.out_dir / "dense.ply", dense_W);
  MissionMetrics& m = result_.metrics;
  m.dense_points = static_cast<int>(dense_W.size());
  if (!dense_W.empty()) m.dense_median_err_m = evaluate_cloud(dense_W.points, *truth_).median_m;
  dense_W_ = std::move(dense_W);
}

}  // namespace vbic::scenario::detail
