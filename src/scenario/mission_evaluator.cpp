#include "mission_evaluator.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <numbers>

namespace vbic::scenario::detail {

double window_mean(std::span<const LogRow> log, std::size_t first_row, std::size_t last, std::size_t window_rows,
                   double (*value)(const LogRow&)) {
  const std::size_t first = last + 1 >= first_row + window_rows ? last + 1 - window_rows : first_row;
  double sum = 0;
  for (std::size_t k = first; k <= last; ++k) sum += value(log[k]);
  return sum / static_cast<double>(last - first + 1);
}

TouchAccuracy evaluate_touch(std::span<const LogRow> log, std::size_t touch_row, double touch_s, double f_d,
                             std::size_t window_rows) {
  TouchAccuracy out;
  // The last entry into the 5 % band of the true force (filtered as the sensor's) before the slide.
  for (std::size_t k = touch_row; k < log.size(); ++k) {
    const bool in = std::abs(window_mean(log, touch_row, k, window_rows, [](const LogRow& r) { return r.normal_force_N; }) - f_d) <=
                    0.05 * f_d;
    if (!in) out.force_settle_s = NAN;
    if (in && std::isnan(out.force_settle_s)) out.force_settle_s = log[k].sample.time_s - touch_s;
  }
  for (std::size_t k = touch_row; k < log.size() && log[k].sample.time_s <= touch_s + 1.0; ++k) {
    out.first_touch_peak_N = std::max(out.first_touch_peak_N, log[k].normal_force_N);
  }
  return out;
}

SlideAccuracy evaluate_slide(std::span<const LogRow> slide_rows, const planning::InteractionTrajectory& traj) {
  SlideAccuracy out;
  double force_sq = 0, path_sq = 0;
  int contact = 0;
  for (const LogRow& row : slide_rows) {
    const LoopSample& s = row.sample;
    const planning::DesiredState d = traj.at(s.trajectory_time_s);
    ++out.ticks;
    contact += s.in_contact;
    const double error = row.normal_force_N - d.f_d;
    force_sq += error * error;
    Eigen::Vector3d e = s.X_WE.translation() - d.p_WF;
    e -= e.dot(d.n_W) * d.n_W;
    path_sq += e.squaredNorm();
    out.tank_min_J = std::min(out.tank_min_J, s.tank_J);
    if (!out.X_WB_mid_slide && s.trajectory_time_s >= 0.5 * traj.duration()) out.X_WB_mid_slide = s.X_WB;
  }
  if (out.ticks) {
    out.force_rmse_N = std::sqrt(force_sq / out.ticks);
    out.path_rmse_m = std::sqrt(path_sq / out.ticks);
    out.contact_fraction = static_cast<double>(contact) / out.ticks;
  }
  return out;
}

int contact_losses(std::span<const LogRow> log, std::size_t from) {
  int losses = 0;
  for (std::size_t k = from; k < log.size(); ++k) losses += !log[k].sample.in_contact;
  return losses;
}

FlightAccuracy evaluate_flight(std::span<const LogRow> log) {
  FlightAccuracy out;
  if (log.empty()) return out;
  constexpr double kDeg = std::numbers::pi / 180.0;
  // What the controller was told against the truth, at every control tick.
  double position_sq = 0, attitude_sq = 0;
  for (const LogRow& row : log) {
    const geometry::Posed e = geometry::inverse(row.sample.X_WB) * row.sample.X_WB_measured;
    position_sq += (row.sample.X_WB_measured.translation() - row.sample.X_WB.translation()).squaredNorm();
    attitude_sq += std::pow(Eigen::AngleAxisd(e.linear()).angle() / kDeg, 2);
  }
  // The energy audit's worst drift from its value at the first tick.
  const double E0 = log.front().sample.energy_balance_J();
  double drift = 0;
  for (const LogRow& row : log) drift = std::max(drift, std::abs(row.sample.energy_balance_J() - E0));
  out.energy_balance_drift_J = drift;
  out.state_position_rmse_m = std::sqrt(position_sq / static_cast<double>(log.size()));
  out.state_attitude_rmse_deg = std::sqrt(attitude_sq / static_cast<double>(log.size()));
  return out;
}

CameraAccuracy evaluate_cameras(std::span<const CameraRecord> cameras, std::span<const perception::TrajectoryPose> estimated,
                                const geometry::Posed& X_WM) {
  CameraAccuracy out;
  // In W through the map's registration (no alignment to the truth).
  double sum_sq = 0;
  int n = 0;
  for (std::size_t k = 0; k < cameras.size(); ++k) {
    out.t_true.push_back(cameras[k].time_s);
    out.X_WC_true.push_back(cameras[k].X_WC_true);
    if (k < estimated.size() && estimated[k].status == perception::TrackingStatus::ok) {
      const geometry::Posed X_WC = X_WM * estimated[k].X_MC;
      sum_sq += (X_WC.translation() - cameras[k].X_WC_true.translation()).squaredNorm();
      ++n;
      out.t_estimated.push_back(estimated[k].timestamp_s);
      out.X_WC_estimated.push_back(X_WC);
    }
  }
  out.ate_rmse_m = n ? std::sqrt(sum_sq / n) : NAN;
  // The drift over a second, on the tracked frames (their true poses beside their estimates).
  std::vector<double> t;
  std::vector<geometry::Posed> X_true;
  for (std::size_t k = 0; k < cameras.size() && k < estimated.size(); ++k) {
    if (estimated[k].status != perception::TrackingStatus::ok) continue;
    t.push_back(cameras[k].time_s);
    X_true.push_back(cameras[k].X_WC_true);
  }
  out.rpe_1s = relative_pose_error(t, X_true, out.X_WC_estimated, 1.0);
  return out;
}

}  // namespace vbic::scenario::detail
