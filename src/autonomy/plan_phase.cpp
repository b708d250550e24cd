#include "vbic/autonomy/plan_phase.hpp"

#include "vbic/autonomy/default_gains.hpp"
#include "vbic/planning/curve_plane.hpp"
#include "vbic/planning/curve_sampling.hpp"
#include "vbic/planning/directed_projection.hpp"
#include "vbic/planning/footpoint_gaps.hpp"
#include "vbic/planning/footpoint_smoothing.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <numbers>
#include <string>

namespace vbic::autonomy {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Per footpoint: its normal, f_d, the nominal frame and a bound of the centre of mass'
// acceleration there (the slide's ramp plus v² times the path's curvature at the sample).
ContactAttitudePlan plan_attitude(const MissionParams& params, const robot::MultirotorDescription& robot,
                                  const std::vector<double>& theta, const std::vector<planning::Footpoint>& footpoints,
                                  const std::function<double(double)>& f_d, const planning::InteractionTrajectory& nominal) {
  std::vector<ContactSample> samples(footpoints.size());
  const double v = params.timing.slide_speed_mps;
  for (std::size_t k = 0; k < footpoints.size(); ++k) {
    ContactSample& s = samples[k];
    s.n_W = footpoints[k].n_WF.normalized();
    s.f_d_N = f_d(theta[k]);
    s.R_WD_nominal = nominal.sample_R_WD(k);
    double curvature = 0;
    if (k > 0 && k + 1 < footpoints.size()) {
      const Eigen::Vector3d a = footpoints[k - 1].p_WF, b = footpoints[k].p_WF, c = footpoints[k + 1].p_WF;
      const double abc = (b - a).norm() * (c - b).norm() * (c - a).norm();
      if (abc > 1e-12) curvature = 2.0 * (b - a).cross(c - a).norm() / abc;  // of the circle through the three
    }
    s.accel_mps2 = std::min(1e3, params.timing.max_accel_mps2 + v * v * curvature);
    if (params.force_feedback.enabled && footpoints.size() > 1) {  // the way the tip slides, for the friction's direction
      const Eigen::Vector3d chord = footpoints[std::min(k + 1, footpoints.size() - 1)].p_WF - footpoints[k > 0 ? k - 1 : 0].p_WF;
      const Eigen::Vector3d t = chord - chord.dot(s.n_W) * s.n_W;
      if (t.norm() > 1e-9) s.slide_direction_W = t.normalized();
    }
  }
  ContactAttitudeParams p;
  p.roll_free = params.curve.roll_free;
  p.max_tilt_rad = params.curve.max_tilt_deg * kDeg;
  p.friction = params.friction;
  p.disturbance_N = kWindSigmas * params.wind_gust_N;
  p.min_margin_N = kMinRotorMarginN;
  p.comfort_margin_N = kComfortRotorMarginN;
  if (params.force_feedback.enabled) {
    // The slide as the loop with the force sensor flies it (autonomy/contact_attitude.hpp): friction
    // along the path; the gusts (which the rotors now carry in full, the normal part too) and the
    // controller's corrections to its noisy state as Gaussian rotor deviations, kWindSigmas σ.
    p.friction_along_path = true;
    p.disturbance_N = 0.0;
    p.gust_std_N = params.wind_gust_N;
    p.correction_std_N = control::WrenchEnvelope(robot).correction_std_N(interaction_gains(robot, params.gains), params.state_noise);
    p.sigmas = kWindSigmas;
    p.min_margin_N = 0.0;  // kMinRotorMarginN stood for the corrections, which k σ now counts
  }
  return plan_contact_attitude(robot, samples, p);
}

}  // namespace

PlanOutcome plan_contact(const MissionParams& params, const robot::MultirotorDescription& robot,
                         const control::ImpedanceGains& contact_gains, const geometry::PointCloud& map_W,
                         const geometry::PointCloud& dense_W) {
  params.validate();
  const MissionCurve& c = params.curve;
  PlanOutcome out;
  const planning::CurvePlane plane = planning::make_curve_plane(c.origin_W, c.direction_W, c.up_W);
  const std::unique_ptr<planning::Curve> curve = planning::make_curve(c.spec, c.polyline);
  const std::vector<planning::CurveSample> samples = planning::sample_by_count(*curve, c.samples);
  if (map_W.size() < kMinPlanPoints) {
    out.failure = PhaseFailure{PhaseStatus::too_few_map_points, "the map has " + std::to_string(map_W.size()) + " points"};
    return out;
  }
  planning::ProjectionParams projection;
  projection.method = c.method;
  // The feature map first: its points are bundle-adjusted, its normals the better ones
  // (measured: 0.5° against 1–10° from the dense cloud's stereo bumps). The dense cloud only
  // fills the rays that fall into the feature map's holes.
  const planning::DirectedProjector projector(map_W, plane.direction, projection);
  std::optional<planning::DirectedProjector> dense;
  if (dense_W.size() >= kMinPlanPoints) dense.emplace(dense_W, plane.direction, projection);
  ContactPlan& plan = out.plan;
  const double max_normal_sigma_rad = c.max_normal_sigma_deg * std::numbers::pi / 180.0;
  plan.projection = planning::project_curve(samples, plane, projector, dense ? &*dense : nullptr, 1, max_normal_sigma_rad);
  const std::vector<double>& theta = plan.projection.theta;
  const std::vector<Eigen::Vector3d>& starts = plan.projection.starts_W;
  std::vector<planning::Footpoint> footpoints = plan.projection.footpoints;
  plan.raw_ok = static_cast<int>(
      std::count_if(footpoints.begin(), footpoints.end(), [](const planning::Footpoint& f) { return f.ok(); }));
  plan.bridged = planning::bridge_gaps(starts, plane.direction, footpoints, c.bridge_gaps_m);
  // What the trajectory follows: the footpoints smoothed along the path.
  plan.footpoints = planning::smooth_along_path(starts, plane.direction, footpoints, c.smoothing_m, curve->is_closed());
  for (std::size_t k = 0; k < plan.footpoints.size() && !plan.first_bad; ++k) {
    if (plan.footpoints[k].status != planning::FootpointStatus::ok) plan.first_bad = k;
  }
  // A closer look is worth it for up to 3 holes in the cloud (not for grazing rays, the target's
  // edge or a curve off the target), and only with a dense cloud to fill them.
  if (plan.first_bad && params.dense_cloud) plan.hole_points_W = planning::hole_look_points(starts, plane.direction, plan.footpoints, 3);
  // Normals still uncertain after the dense cloud was asked: a closer look at up to 3 runs of them.
  if (params.dense_cloud && plan.projection.uncertain > 0) {
    plan.uncertain_points_W = planning::uncertain_look_points(plan.projection.footpoints, max_normal_sigma_rad, 3);
  }
  if (plan.first_bad) {
    const auto ok = std::count_if(plan.footpoints.begin(), plan.footpoints.end(), [](const planning::Footpoint& f) { return f.ok(); });
    out.failure = PhaseFailure{PhaseStatus::footpoint_not_ok,
                               "footpoint " + std::to_string(*plan.first_bad) + " is " +
                                   std::string(planning::to_string(plan.footpoints[*plan.first_bad].status)) + " (" +
                                   std::to_string(ok) + "/" + std::to_string(plan.footpoints.size()) + " ok)"};
    return out;
  }
  const double f0 = params.force_start_N, f1 = params.force_end_N;
  const double th0 = theta.front(), th1 = theta.back();
  planning::InteractionParams ip;
  ip.stiffness_x_N_per_m = normal_stiffness_N_per_m(contact_gains);  // the offset the controller will press with
  ip.timing.speed_mps = params.timing.slide_speed_mps;
  ip.timing.max_accel_mps2 = params.timing.max_accel_mps2;
  const auto f_d = [=](double th) { return th1 > th0 ? f0 + (f1 - f0) * (th - th0) / (th1 - th0) : f0; };
  plan.trajectory.emplace(theta, plan.footpoints, f_d, planning::constant_profile(c.roll_deg * kDeg), ip);
  // The wrench envelope (autonomy/contact_attitude.hpp).
  plan.attitude = plan_attitude(params, robot, theta, plan.footpoints, f_d, *plan.trajectory);
  const ContactAttitudePlan& attitude = *plan.attitude;
  if (attitude.first_infeasible) {
    const std::size_t k = *attitude.first_infeasible;
    char why[240];
    std::snprintf(why, sizeof why,
                  "sample %zu (theta %.4g) is outside the wrench envelope: rotor %d runs into its %s thrust (worst-case "
                  "margin %.2f N, nominal attitude %.2f N, asked %.2f N)",
                  k, theta[k], attitude.infeasible_rotor + 1, attitude.infeasible_at_upper ? "maximum" : "minimum",
                  attitude.margin_N[k], attitude.nominal_margin_N[k], kMinRotorMarginN);
    out.failure = PhaseFailure{PhaseStatus::infeasible, why};
    return out;
  }
  if (attitude.deviates) {
    ip.stiffness_tangential_N_per_m = contact_gains.stiffness.K_t(1, 1);
    plan.trajectory.emplace(theta, plan.footpoints, f_d, attitude.R_WD, ip);
  }
  return out;
}

std::string describe_uncertain_normals(const planning::CurveProjection& projection, double max_normal_sigma_deg) {
  if (projection.surer_from_fallback == 0 && projection.uncertain == 0) return {};
  char line[160];
  std::snprintf(line, sizeof line, "; normals: %d surer from the dense cloud, %d still uncertain (sigma > %.3g deg)",
                projection.surer_from_fallback, projection.uncertain, max_normal_sigma_deg);
  return line;
}

std::string describe_attitude(const ContactAttitudePlan& attitude) {
  if (!attitude.deviates || attitude.margin_N.empty()) return {};
  const double min_margin = *std::min_element(attitude.margin_N.begin(), attitude.margin_N.end());
  const double min_nominal = *std::min_element(attitude.nominal_margin_N.begin(), attitude.nominal_margin_N.end());
  const double max_tilt = *std::max_element(attitude.tilt_rad.begin(), attitude.tilt_rad.end());
  const auto [lo, hi] = std::minmax_element(attitude.roll_rad.begin(), attitude.roll_rad.end());
  char line[240];
  std::snprintf(line, sizeof line,
                "; attitude chosen inside the wrench envelope: rotor margin >= %.2f N (nominal %.2f N), tilt <= %.1f deg, "
                "roll %+.0f..%+.0f deg",
                min_margin, min_nominal, max_tilt / kDeg, *lo / kDeg, *hi / kDeg);
  return line;
}

PlanOutcome plan(MissionFlight& flight, const MapProducts& map) {
  flight.set_phase(MissionPhase::plan);
  const double t0 = flight.time_s();
  PlanOutcome out = plan_contact(flight.params(), flight.robot(), flight.contact_gains(), map.map_W, map.dense_W);
  const ContactPlan& plan = out.plan;
  if (!plan.projection.footpoints.empty()) flight.observer().on_plan(plan);
  if (out.failure) {
    flight.report({MissionPhase::plan, out.failure->status,
                   out.failure->status == PhaseStatus::too_few_map_points ? std::to_string(map.map_W.size()) + " map points"
                                                                          : out.failure->message,
                   t0, t0});
    return out;
  }
  char line[320];
  std::snprintf(line, sizeof line, "%zu footpoints ok (%d from the dense cloud, %d bridged); slide %.1f s", plan.footpoints.size(),
                plan.projection.from_fallback, plan.bridged, plan.trajectory->duration());
  std::strncat(line, describe_uncertain_normals(plan.projection, flight.params().curve.max_normal_sigma_deg).c_str(),
               sizeof line - std::strlen(line) - 1);
  std::strncat(line, describe_attitude(*plan.attitude).c_str(), sizeof line - std::strlen(line) - 1);
  flight.report({MissionPhase::plan, PhaseStatus::ok, line, t0, t0});
  return out;
}

}  // namespace vbic::autonomy
