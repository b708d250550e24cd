// Planning on the map: the curve projected onto the clouds, gaps bridged, the trajectory made,
// and a closer look at the holes the curve fell into.
#include "mission_phases.hpp"

namespace vbic::scenario::detail {

std::optional<PhaseFailure> Mission::plan() {
  phase_ = Phase::plan;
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
    report({"plan", "too_few_map_points", std::to_string(map_W_.size()) + " map points", t0, t0});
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
  planning::CurveProjection projection = planning::project_curve(samples, plane, projector, dense ? &*dense : nullptr);
  const std::vector<double>& theta = projection.theta;
  const std::vector<Eigen::Vector3d>& starts = projection.starts_W;
  std::vector<planning::Footpoint>& footpoints = projection.footpoints;
  const int filled = projection.from_fallback;
  io::write_file_atomically(options_.out_dir / "projected.csv",
                            [&](std::ostream& out) { planning::write_projection_table(out, theta, starts, footpoints); });
  const auto raw_ok = std::count_if(footpoints.begin(), footpoints.end(), [](const planning::Footpoint& f) { return f.ok(); });
  const int bridged = planning::bridge_gaps(starts, plane.direction, footpoints, sc_.curve.bridge_gaps_m);
  // What the trajectory follows: the footpoints smoothed along the path (the raw projection is
  // in projected.csv); the metrics measure these against the true mesh.
  footpoints = planning::smooth_along_path(starts, plane.direction, footpoints, sc_.curve.smoothing_m, curve->is_closed());
  MissionMetrics& m = result_.metrics;
  std::optional<std::size_t> first_bad;
  for (std::size_t k = 0; k < footpoints.size() && !first_bad; ++k) {
    if (footpoints[k].status != planning::FootpointStatus::ok) first_bad = k;
  }
  const FootpointAccuracy accuracy = evaluate_footpoints(footpoints, *truth_);
  m.ok_fraction = static_cast<double>(raw_ok) / static_cast<double>(footpoints.size());  // of the projection itself
  m.footpoints_from_dense = filled;
  m.footpoints_bridged = bridged;
  m.footpoint_rmse_m = accuracy.rmse_m;
  m.normal_mean_err_deg = accuracy.normal_mean_err_deg;
  // A closer look is worth it for up to 3 holes in the cloud (not for grazing rays, the target's
  // edge or a curve off the target), and only with a dense cloud to fill them.
  hole_points_W_.clear();
  if (first_bad && sc_.mapping.dense) hole_points_W_ = planning::hole_look_points(starts, plane.direction, footpoints, 3);
  if (first_bad) {
    const std::string why = "footpoint " + std::to_string(*first_bad) + " is " +
                            std::string(planning::to_string(footpoints[*first_bad].status)) + " (" + std::to_string(accuracy.ok) + "/" +
                            std::to_string(footpoints.size()) + " ok)";
    report({"plan", "footpoint_not_ok", why, t0, t0});
    return PhaseFailure{"footpoint_not_ok", why};
  }
  const double f0 = sc_.force.start_N, f1 = sc_.force.end_N;
  const double th0 = theta.front(), th1 = theta.back();
  planning::InteractionParams ip;
  ip.stiffness_x_N_per_m = normal_stiffness_N_per_m(contact_gains_);  // the offset the controller will press with
  ip.timing.speed_mps = sc_.timing.slide_speed_mps;
  ip.timing.max_accel_mps2 = sc_.timing.max_accel_mps2;
  const auto f_d = [=](double th) { return th1 > th0 ? f0 + (f1 - f0) * (th - th0) / (th1 - th0) : f0; };
  trajectory_.emplace(theta, footpoints, f_d, planning::constant_profile(sc_.curve.roll_deg * kDeg), ip);
  // The wrench envelope: every sample's attitude checked (and, where the nominal one is short of
  // margin, chosen) before the vehicle leaves for the contact (autonomy/contact_attitude.hpp).
  const autonomy::ContactAttitudePlan attitude = plan_attitude(theta, footpoints, f_d);
  write_envelope_table(theta, footpoints, attitude);
  if (attitude.first_infeasible) {
    const std::size_t k = *attitude.first_infeasible;
    char why[240];
    std::snprintf(why, sizeof why,
                  "sample %zu (theta %.4g) is outside the wrench envelope: rotor %d runs into its %s thrust (worst-case "
                  "margin %.2f N, nominal attitude %.2f N, asked %.2f N)",
                  k, theta[k], attitude.infeasible_rotor + 1, attitude.infeasible_at_upper ? "maximum" : "minimum",
                  attitude.margin_N[k], attitude.nominal_margin_N[k], kMinRotorMarginN);
    report({"plan", "infeasible", why, t0, t0});
    say(std::string("plan: ") + why);
    return PhaseFailure{"infeasible", why};
  }
  if (attitude.deviates) {
    ip.stiffness_tangential_N_per_m = contact_gains_.stiffness.K_t(1, 1);
    trajectory_.emplace(theta, footpoints, f_d, attitude.R_WD, ip);
  }
  char line[320];
  std::snprintf(line, sizeof line,
                "%zu footpoints ok (%d from the dense cloud, %d bridged), RMS error %.1f mm, normals %.1f deg; slide %.1f s",
                footpoints.size(), filled, bridged, 1e3 * m.footpoint_rmse_m, m.normal_mean_err_deg, trajectory_->duration());
  if (attitude.deviates) {
    const double min_margin = *std::min_element(attitude.margin_N.begin(), attitude.margin_N.end());
    const double min_nominal = *std::min_element(attitude.nominal_margin_N.begin(), attitude.nominal_margin_N.end());
    const double max_tilt = *std::max_element(attitude.tilt_rad.begin(), attitude.tilt_rad.end());
    const auto [lo, hi] = std::minmax_element(attitude.roll_rad.begin(), attitude.roll_rad.end());
    const std::size_t used = std::strlen(line);
    std::snprintf(line + used, sizeof line - used,
                  "; attitude chosen inside the wrench envelope: rotor margin >= %.2f N (nominal %.2f N), tilt <= %.1f deg, "
                  "roll %+.0f..%+.0f deg",
                  min_margin, min_nominal, max_tilt / kDeg, *lo / kDeg, *hi / kDeg);
  }
  report({"plan", "ok", line, t0, t0});
  say(std::string("plan: ") + line);
  return std::nullopt;
}

// Per footpoint: its normal, f_d, the nominal frame and a bound of the centre of mass'
// acceleration there (the slide's ramp plus v² times the path's curvature at the sample).
autonomy::ContactAttitudePlan Mission::plan_attitude(const std::vector<double>& theta,
                                                     const std::vector<planning::Footpoint>& footpoints,
                                                     const std::function<double(double)>& f_d) const {
  std::vector<autonomy::ContactSample> samples(footpoints.size());
  const double v = sc_.timing.slide_speed_mps;
  for (std::size_t k = 0; k < footpoints.size(); ++k) {
    autonomy::ContactSample& s = samples[k];
    s.n_W = footpoints[k].n_WF.normalized();
    s.f_d_N = f_d(theta[k]);
    s.R_WD_nominal = trajectory_->sample_R_WD(k);
    double curvature = 0;
    if (k > 0 && k + 1 < footpoints.size()) {
      const Eigen::Vector3d a = footpoints[k - 1].p_WF, b = footpoints[k].p_WF, c = footpoints[k + 1].p_WF;
      const double abc = (b - a).norm() * (c - b).norm() * (c - a).norm();
      if (abc > 1e-12) curvature = 2.0 * (b - a).cross(c - a).norm() / abc;  // of the circle through the three
    }
    s.accel_mps2 = std::min(1e3, sc_.timing.max_accel_mps2 + v * v * curvature);
    if (sc_.gains.force_feedback && footpoints.size() > 1) {  // the way the tip slides, for the friction's direction
      const Eigen::Vector3d chord = footpoints[std::min(k + 1, footpoints.size() - 1)].p_WF - footpoints[k > 0 ? k - 1 : 0].p_WF;
      const Eigen::Vector3d t = chord - chord.dot(s.n_W) * s.n_W;
      if (t.norm() > 1e-9) s.slide_direction_W = t.normalized();
    }
  }
  autonomy::ContactAttitudeParams p;
  p.roll_free = sc_.curve.roll_free;
  p.max_tilt_rad = sc_.curve.max_tilt_deg * kDeg;
  p.friction = sc_.target.friction;
  p.disturbance_N = kWindSigmas * sc_.noise.wind_gust_N;
  p.min_margin_N = kMinRotorMarginN;
  p.comfort_margin_N = kComfortRotorMarginN;
  if (sc_.gains.force_feedback) {
    // The slide as the loop with the force sensor flies it (autonomy/contact_attitude.hpp): friction
    // along the path; the gusts (which the rotors now carry in full, the normal part too) and the
    // controller's corrections to its noisy state as Gaussian rotor deviations, kWindSigmas σ.
    control::StateNoise noise;
    noise.position_m = sc_.noise.mocap_position_m;
    noise.attitude_rad = sc_.noise.mocap_attitude_rad;
    noise.linear_velocity_mps = sim::MotionCaptureParams{}.linear_velocity_noise_mps;
    noise.angular_velocity_radps = sim::MotionCaptureParams{}.angular_velocity_noise_radps;
    p.friction_along_path = true;
    p.disturbance_N = 0.0;
    p.gust_std_N = sc_.noise.wind_gust_N;
    p.correction_std_N = control::WrenchEnvelope(robot_).correction_std_N(contact_gains_, noise);
    p.sigmas = kWindSigmas;
    p.min_margin_N = 0.0;  // kMinRotorMarginN stood for the corrections, which k σ now counts
  }
  return autonomy::plan_contact_attitude(robot_, samples, p);
}

// envelope.csv: the plan's margin along the path (tools/plot_run.py draws it beside the force).
void Mission::write_envelope_table(const std::vector<double>& theta, const std::vector<planning::Footpoint>& footpoints,
                                   const autonomy::ContactAttitudePlan& a) const {
  std::vector<Eigen::Vector3d> p(footpoints.size());
  for (std::size_t k = 0; k < p.size(); ++k) p[k] = footpoints[k].p_WF;
  const std::vector<double> s = planning::cumulative_chord_length(p);
  io::write_file_atomically(options_.out_dir / "envelope.csv", [&](std::ostream& out) {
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

// A closer look at each hole the curve fell into: the vehicle flies level to face it along the
// projection direction at 60 % of the scan's standoff, holds for a second while the camera
// tracks, and the dense points of those frames (at their tracked poses) join the dense cloud.
std::optional<PhaseFailure> Mission::rescan_holes() {
  phase_ = Phase::rescan;
  rescanned_ = true;
  const double t0 = world_->time_s();
  const Eigen::Vector3d n = planning::make_curve_plane(sc_.curve.origin_W, sc_.curve.direction_W, sc_.curve.up_W).direction;
  // The camera looks along x_B with the body level: along the projection direction's
  // horizontal part, or (a direction near vertical) the way the vehicle believes it faces now
  // (its state estimate or motion capture: the robot cannot read the simulator's truth).
  Eigen::Vector3d look(n.x(), n.y(), 0.0);
  if (look.norm() < 0.3) look = believed_X_WB().linear().col(0).cwiseProduct(Eigen::Vector3d(1, 1, 0));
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
    builder.add(mapping_->dense_points_C(images), X_MC);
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
  report({"rescan", added_M.empty() ? "nothing_seen" : "ok", line, t0, world_->time_s()});
  say(std::string("rescan: ") + line);
  return std::nullopt;
}

}  // namespace vbic::scenario::detail
