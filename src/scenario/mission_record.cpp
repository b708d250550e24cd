// The simulated mission as the robot's mission's observer: every tick logged beside the truth,
// frames dumped, the run's outputs written as the phases hand them on, and each phase's
// products measured against the truth (mission_evaluator.hpp, mission_evaluation.hpp).
#include "mission_evaluator.hpp"
#include "mission_run.hpp"

#include "vbic/autonomy/contact_phases.hpp"
#include "vbic/autonomy/plan_phase.hpp"
#include "vbic/io/atomic_file.hpp"
#include "vbic/io/footpoint_ply.hpp"
#include "vbic/io/frame_folder.hpp"
#include "vbic/io/image.hpp"
#include "vbic/io/point_cloud_io.hpp"
#include "vbic/perception/map_output.hpp"
#include "vbic/planning/projection_table.hpp"
#include "vbic/planning/timing.hpp"
#include "vbic/render/renderer_backend.hpp"
#include "vbic/scenario/robot_model.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <numbers>

namespace vbic::scenario::detail {
namespace {

using autonomy::MissionPhase;
using autonomy::PhaseStatus;

constexpr double kDeg = std::numbers::pi / 180.0;

// envelope.csv: the plan's margin along the path (tools/plot_run.py draws it beside the force).
void write_envelope_table(const std::filesystem::path& path, const std::vector<double>& theta,
                          const std::vector<planning::Footpoint>& footpoints, const autonomy::ContactAttitudePlan& a) {
  std::vector<Eigen::Vector3d> p(footpoints.size());
  for (std::size_t k = 0; k < p.size(); ++k) p[k] = footpoints[k].p_WF;
  const std::vector<double> s = planning::cumulative_chord_length(p);
  io::write_file_atomically(path, [&](std::ostream& out) {
    out << "k,theta,arc_length_m,normal_pitch_deg,margin_N,nominal_margin_N,worst_rotor,tilt_deg,roll_deg\n";
    char row[200];
    for (std::size_t k = 0; k < theta.size(); ++k) {
      const double pitch = std::asin(std::clamp(footpoints[k].n_WF.normalized().z(), -1.0, 1.0)) / kDeg;
      std::snprintf(row, sizeof row, "%zu,%.9g,%.6f,%.3f,%.4f,%.4f,%d,%.3f,%.3f\n", k, theta[k], s[k] - s.front(), pitch,
                    a.margin_N[k], a.nominal_margin_N[k], a.worst_rotor[k] + 1, a.tilt_rad[k] / kDeg, a.roll_rad[k] / kDeg);
      out << row;
    }
  });
}

}  // namespace

void MissionRun::on_phase(MissionPhase phase) {
  if (phase == MissionPhase::slide) slide_first_row_ = log_.size();
  if (recording::RecordingWriter* writer = loop_->recording_writer()) writer->phase(loop_->plant().time_s(), autonomy::to_string(phase));
}

void MissionRun::on_tick(const autonomy::ControlRecord& record, MissionPhase phase) {
  log_.push_back({loop_->join_truth(record), phase, normal_force()});
}

// The left depth of a stereo pair only for a dumped frame: stereo mapping never reads it.
void MissionRun::before_capture(int index) {
  const bool dump = options_.dump_every > 0 && index % options_.dump_every == 0;
  if (camera_.stereo && camera_.stereo_left_depth != dump) {
    camera_.stereo_left_depth = dump;
    loop_->plant().set_camera(camera_);
  }
}

void MissionRun::on_capture(int index, const autonomy::FrameRecord& frame, const perception::CameraImages& images) {
  const SimulatedPlant& plant = loop_->plant();
  const geometry::Posed& X_WC = plant.last_capture_X_WC();
  if (options_.dump_every > 0 && index % options_.dump_every == 0) {
    const std::string name = io::frame_file_name(static_cast<int>(dumped_t_.size()));  // contiguous: n-th file, n-th pose
    io::write_rgb_png(options_.out_dir / "frames" / "colour" / name, images.colour);
    if (camera_.stereo) io::write_rgb_png(options_.out_dir / "frames" / "right" / name, images.right);
    io::write_depth_png(options_.out_dir / "frames" / "depth" / name, camera_.stereo ? plant.last_capture_left_depth() : images.depth);
    dumped_t_.push_back(frame.time_s);
    dumped_X_WC_.push_back(X_WC);
  }
  cameras_.push_back({frame.time_s, X_WC, frame.X_WC_believed, perception::TrackingStatus::not_initialized});
}

void MissionRun::on_tracked(int index, const perception::TrackResult& result) {
  cameras_[static_cast<std::size_t>(index)].status = result.status;
}

void MissionRun::on_imu_calibrated(const autonomy::ImuBiases& biases) {
  char line[160];
  std::snprintf(line, sizeof line, "visual state source: IMU biases measured at rest (%.4f m/s2, %.5f rad/s; residual %.4f m/s2)",
                biases.accel_B.norm(), biases.gyro_B.norm(), (biases.accel_B - loop_->plant().imu_model().accel_bias()).norm());
  say(line);
}

void MissionRun::on_map(const autonomy::MapProducts& map) {
  MissionMetrics& m = result_.metrics;
  m.frames = map.summary.frames;
  m.frames_lost = map.summary.frames_lost;
  m.keyframes = map.summary.keyframes;
  if (!map.registered) return;
  // Camera trajectory against the truth.
  const CameraAccuracy cameras = evaluate_cameras(cameras_, map.trajectory_M, map.X_WM);
  m.ate_rmse_m = cameras.ate_rmse_m;
  m.rpe_1s_m = cameras.rpe_1s.translation_rmse_m;
  m.rpe_1s_deg = cameras.rpe_1s.rotation_rmse_deg;
  io::write_tum_poses(options_.out_dir / "trajectory_true.txt", cameras.t_true, cameras.X_WC_true);
  io::write_tum_poses(options_.out_dir / "trajectory_estimated.txt", cameras.t_estimated, cameras.X_WC_estimated);
  perception::write_map_ply(options_.out_dir / "map.ply", map.points_W, "world frame W (z up)");
  m.map_points = static_cast<int>(map.points_W.size());
  if (params_.dense_cloud) {
    if (!map.dense_W.empty()) io::write_point_cloud_ply(options_.out_dir / "dense.ply", map.dense_W);
    m.dense_points = static_cast<int>(map.dense_W.size());
    if (!map.dense_W.empty()) m.dense_median_err_m = evaluate_cloud(map.dense_W.points, *truth_).median_m;
  }
  if (!map.map_W.empty()) {
    const CloudAccuracy accuracy = evaluate_cloud(map.map_W.points, *truth_);
    m.map_median_err_m = accuracy.median_m;
    m.map_within_1cm = accuracy.within_1cm;
  }
}

void MissionRun::on_dense_extended(const geometry::PointCloud& dense_W, std::size_t added) {
  result_.metrics.dense_points = static_cast<int>(dense_W.size());
  if (added > 0) io::write_point_cloud_ply(options_.out_dir / "dense.ply", dense_W);  // what the planner uses
}

void MissionRun::on_plan(const autonomy::ContactPlan& plan) {
  const planning::CurveProjection& projection = plan.projection;
  io::write_file_atomically(options_.out_dir / "projected.csv", [&](std::ostream& out) {
    planning::write_projection_table(out, projection.theta, projection.starts_W, projection.footpoints);
  });
  // The footpoints the trajectory follows, for a viewer beside map.ply (io/footpoint_ply.hpp).
  io::write_footpoints_ply(options_.out_dir / "footpoints.ply", plan.footpoints);
  // The footpoints the trajectory follows (smoothed) against the true mesh.
  plan_accuracy_ = evaluate_footpoints(plan.footpoints, *truth_);
  MissionMetrics& m = result_.metrics;
  m.ok_fraction = static_cast<double>(plan.raw_ok) / static_cast<double>(plan.footpoints.size());  // of the projection itself
  m.footpoints_from_dense = projection.from_fallback;
  m.footpoints_bridged = plan.bridged;
  m.footpoint_rmse_m = plan_accuracy_.rmse_m;
  m.normal_mean_err_deg = plan_accuracy_.normal_mean_err_deg;
  if (plan.attitude) write_envelope_table(options_.out_dir / "envelope.csv", projection.theta, plan.footpoints, *plan.attitude);
  attitude_note_ = autonomy::describe_uncertain_normals(projection, params_.curve.max_normal_sigma_deg) +
                  (plan.attitude ? autonomy::describe_attitude(*plan.attitude) : std::string());
  trajectory_ = plan.trajectory;
}

void MissionRun::on_touch(const autonomy::ContactRecord& touch) {
  touch_ = touch;
  touch_row_ = log_.size() - 1;
}

// Evaluated on the true contact force (averaged as the sensor's).
void MissionRun::on_pressed(const autonomy::ContactRecord& touch) {
  touch_ = touch;
  const TouchAccuracy accuracy = evaluate_touch(log_, touch_row_, touch.touch_s, touch.f_d_N,
                                                autonomy::force_window_ticks(params_.control_rate_hz));
  result_.metrics.force_settle_s = accuracy.force_settle_s;
  result_.metrics.first_touch_peak_N = accuracy.first_touch_peak_N;
}

std::string MissionRun::evaluated_message(const autonomy::PhaseReport& r) {
  const MissionMetrics& m = result_.metrics;
  char line[400];
  if (r.phase == MissionPhase::mapping && r.status == PhaseStatus::ok) {
    std::snprintf(line, sizeof line, "%d points, %d keyframes; ATE %.1f mm, map median error %.1f mm; dense %d points, %.1f mm",
                  m.map_points, m.keyframes, 1e3 * m.ate_rmse_m, 1e3 * m.map_median_err_m, m.dense_points, 1e3 * m.dense_median_err_m);
    return line;
  }
  if (r.phase == MissionPhase::plan && r.status == PhaseStatus::ok && trajectory_) {
    std::snprintf(line, sizeof line,
                  "%zu footpoints ok (%d from the dense cloud, %d bridged), RMS error %.1f mm, normals %.1f deg; slide %.1f s",
                  trajectory_->size(), m.footpoints_from_dense, m.footpoints_bridged, 1e3 * m.footpoint_rmse_m,
                  m.normal_mean_err_deg, trajectory_->duration());
    return line + attitude_note_;
  }
  if (r.phase == MissionPhase::approach && r.status == PhaseStatus::ok) {
    std::snprintf(line, sizeof line,
                  "touched at %.2f s, %+.1f mm from the mapped surface as believed; pressing %.2f N (f_d %.2f N) %.2f s later, peak %.2f N",
                  touch_.touch_s - r.start_s, 1e3 * touch_.surface_shift_m, normal_force(), touch_.f_d_N, r.end_s - touch_.touch_s,
                  m.first_touch_peak_N);
    std::string out = line;
    if (!touch_.settled) out += "; not settled within 5 %";
    return out;
  }
  return r.message;
}

void MissionRun::on_report(const autonomy::PhaseReport& r) {
  if (r.phase == MissionPhase::scan && r.status == PhaseStatus::ok && !dumped_t_.empty()) {
    // The frame folder's pose list and calibration, as vbic render writes them.
    io::write_tum_poses(options_.out_dir / "frames" / "poses.txt", dumped_t_, dumped_X_WC_);
    io::write_camera_yaml(options_.out_dir / "frames" / "camera.yaml",
                          {params_.camera.calibration.intrinsics, params_.camera.stereo ? sc_.camera.baseline_m : 0.0, 1000.0,
                           std::string(perception::to_string(sc_.camera.mode))});
  }
  std::string slide_line;
  if (r.phase == MissionPhase::slide && trajectory_) {
    // Against the truth: the slide's rows, and every row since the touch.
    const SlideAccuracy accuracy = evaluate_slide(std::span<const LogRow>(log_).subspan(slide_first_row_), *trajectory_);
    MissionMetrics& m = result_.metrics;
    m.force_rmse_N = accuracy.force_rmse_N;
    m.path_rmse_m = accuracy.path_rmse_m;
    m.contact_fraction = accuracy.contact_fraction;
    m.tank_min_J = accuracy.tank_min_J;
    m.contact_losses = contact_losses(log_, touch_row_);
    X_WB_mid_slide_ = accuracy.X_WB_mid_slide;
    char line[160];
    std::snprintf(line, sizeof line, "force RMS error %.3f N, path RMS error %.1f mm, contact %.1f %%, tank min %.1f J",
                  m.force_rmse_N, 1e3 * m.path_rmse_m, 100 * m.contact_fraction, m.tank_min_J);
    slide_line = line;
  }
  PhaseReport report{autonomy::to_string(r.phase), autonomy::to_string(r.status),
                     r.phase == MissionPhase::slide && r.status == PhaseStatus::ok ? slide_line : evaluated_message(r), r.start_s,
                     r.end_s};
  const auto now = std::chrono::steady_clock::now();
  report.wall_s = std::chrono::duration<double>(now - last_report_wall_).count();
  last_report_wall_ = now;
  const bool told = r.phase == MissionPhase::mapping ? r.status == PhaseStatus::ok
                    : r.phase == MissionPhase::plan  ? r.status == PhaseStatus::ok || r.status == PhaseStatus::infeasible
                    : r.phase == MissionPhase::approach ? r.status == PhaseStatus::ok
                                                        : r.phase == MissionPhase::rescan || r.phase == MissionPhase::slide;
  if (told) say(report.name + ": " + (r.phase == MissionPhase::slide ? slide_line : report.message));
  result_.phases.push_back(std::move(report));
}

// The vehicle seen from behind and beside its tool, looking at the tip (the paper's Fig. 6a).
void MissionRun::third_person_view(const geometry::Posed& X_WB) const {
  render::RendererParams params;
  params.background_rgb = Eigen::Vector3f(0.92f, 0.94f, 0.97f);
  const std::unique_ptr<render::Renderer> renderer = render::make_renderer(sc_.camera.renderer, params);
  renderer->add_mesh(mesh_, sc_.target.X_WT);
  for (const io::TriangleMesh& part : make_robot_model(robot_)) renderer->add_mesh(part, X_WB);
  const Eigen::Vector3d p_WE = (X_WB * robot_.tool.X_BE).translation();
  const Eigen::Vector3d back = -(X_WB.linear() * Eigen::Vector3d::UnitX());
  const Eigen::Vector3d side = X_WB.linear() * Eigen::Vector3d::UnitY();
  const Eigen::Vector3d p_WC = p_WE + 1.4 * back + 0.9 * side + Eigen::Vector3d(0, 0, 0.6);
  const geometry::PinholeIntrinsics K = geometry::PinholeIntrinsics::from_horizontal_fov(960, 720, 55 * kDeg);
  const render::RenderedView view = renderer->render(K, geometry::look_at_camera_pose(p_WC, 0.5 * (p_WE + X_WB.translation())));
  io::write_rgb_png(options_.out_dir / "figures" / "third_person.png", view.colour);
}

}  // namespace vbic::scenario::detail
