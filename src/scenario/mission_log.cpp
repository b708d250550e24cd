#include "mission_log.hpp"

#include "vbic/io/atomic_file.hpp"
#include "vbic/version.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <ostream>
#include <sstream>

namespace vbic::scenario::detail {
namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

void pose_columns(std::ostream& out, const geometry::Posed& X) {
  const Eigen::Quaterniond q(X.linear());
  out << ',' << num(X.translation().x()) << ',' << num(X.translation().y()) << ',' << num(X.translation().z()) << ','
      << num(q.w()) << ',' << num(q.x()) << ',' << num(q.y()) << ',' << num(q.z());
}

}  // namespace

void write_log_csv(const std::filesystem::path& path, const std::vector<LogRow>& rows) {
  io::write_file_atomically(path, [&](std::ostream& out) {
    out << "t,phase,x,y,z,qw,qx,qy,qz,tip_x,tip_y,tip_z,des_x,des_y,des_z,des_qw,des_qx,des_qy,des_qz,"
           "force_x_E,force_y_E,force_z_E,normal_force,desired_force,in_contact,tank_J,spring_J,kinetic_J,"
           "granted_fraction,allocation_scale,state_x,state_y,state_z,state_qw,state_qx,state_qy,state_qz,"
           "dissipated_J,spilled_J,environment_J,energy_balance_J";
    const std::size_t rotors = rows.empty() ? 0 : static_cast<std::size_t>(rows.front().sample.thrusts_N.size());
    for (std::size_t i = 0; i < rotors; ++i) out << ",thrust_" << i;
    out << '\n';
    for (const LogRow& r : rows) {
      const LoopSample& s = r.sample;
      out << num(s.time_s) << ',' << to_string(r.phase);
      pose_columns(out, s.X_WB);
      out << ',' << num(s.X_WE.translation().x()) << ',' << num(s.X_WE.translation().y()) << ','
          << num(s.X_WE.translation().z());
      pose_columns(out, s.X_WD);
      // The force the tool exerts on the surface is minus what the surface exerts on it.
      out << ',' << num(-s.W_E_contact[3]) << ',' << num(-s.W_E_contact[4]) << ',' << num(-s.W_E_contact[5]) << ','
          << num(r.normal_force_N) << ',' << num(s.desired_force_N) << ',' << (s.in_contact ? 1 : 0) << ','
          << num(s.tank_J) << ',' << num(s.spring_J) << ',' << num(s.kinetic_J) << ',' << num(s.granted_fraction)
          << ',' << num(s.allocation_scale);
      pose_columns(out, s.X_WB_measured);  // what the controller was told: motion capture or the estimate
      out << ',' << num(s.dissipated_J) << ',' << num(s.spilled_J) << ',' << num(s.environment_J) << ','
          << num(s.energy_balance_J());
      for (Eigen::Index i = 0; i < s.thrusts_N.size(); ++i) out << ',' << num(s.thrusts_N[i]);
      out << '\n';
    }
  });
}

namespace {

// The build drawn (metrics.json's `plant`), per rotor in order.
void write_plant(std::ostream& out, const ScenarioFile& scenario, const sim::PlantDeviation& d) {
  // Through a stream (not "[" + std::string: GCC 12 warns falsely of an overlap there).
  auto list = [&](auto&& value) {
    std::ostringstream text;
    text << '[';
    for (std::size_t i = 0; i < d.rotors.size(); ++i) text << (i ? ", " : "") << num(value(d.rotors[i]));
    text << ']';
    return text.str();
  };
  auto vec = [](const Eigen::Vector3d& v) {
    std::ostringstream text;
    text << '[' << num(v.x()) << ", " << num(v.y()) << ", " << num(v.z()) << ']';
    return text.str();
  };
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  out << "  \"plant\": {\"preset\": " << json_string(scenario.plant.preset) << ", \"mass_scale\": " << num(d.mass_scale)
      << ", \"inertia_scale\": " << vec(d.inertia_scale) << ", \"com_offset_m\": " << vec(d.com_offset_B)
      << ", \"rotor_tilt_deg\": " << list([&](const sim::RotorDeviation& r) { return r.tilt_B.norm() * kDeg; })
      << ", \"rotor_offset_m\": " << list([](const sim::RotorDeviation& r) { return r.p_offset_B.norm(); })
      << ", \"thrust_scale\": " << list([](const sim::RotorDeviation& r) { return r.thrust_scale; })
      << ", \"drag_scale\": " << list([](const sim::RotorDeviation& r) { return r.drag_scale; })
      << ", \"time_constant_scale\": " << list([](const sim::RotorDeviation& r) { return r.time_constant_scale; })
      << ", \"idle_thrust_N\": " << num(d.idle_thrust_N) << ", \"max_thrust_N\": " << num(d.max_thrust_N)
      << ", \"max_thrust_rate_N_per_s\": " << num(d.max_thrust_rate_N_per_s) << "},\n";
}

}  // namespace

void write_metrics_json(const std::filesystem::path& path, const MissionResult& r, const ScenarioFile& scenario,
                        const sim::PlantDeviation& plant) {
  const MissionMetrics& m = r.metrics;
  io::write_file_atomically(path, [&](std::ostream& out) {
    out << "{\n  \"vbic_version\": " << json_string(kVersion) << ",\n  \"status\": " << json_string(r.status) << ",\n  \"message\": " << json_string(r.message)
        << ",\n  \"scenario\": " << json_string(scenario.path.string()) << ",\n  \"seed\": " << scenario.seed << ",\n  \"overrides\": [";
    for (std::size_t k = 0; k < scenario.overrides.size(); ++k) out << (k ? ", " : "") << json_string(scenario.overrides[k]);
    out << "]"
        << ",\n  \"state_source\": " << json_string(autonomy::to_string(scenario.state_source)) << ",\n  \"phases\": [";
    for (std::size_t k = 0; k < r.phases.size(); ++k) {
      const PhaseReport& p = r.phases[k];
      out << (k ? "," : "") << "\n    {\"name\": " << json_string(p.name) << ", \"status\": " << json_string(p.status)
          << ", \"message\": " << json_string(p.message) << ", \"start_s\": " << num(p.start_s)
          << ", \"end_s\": " << num(p.end_s) << ", \"wall_s\": " << num(p.wall_s) << "}";
    }
    out << "\n  ],\n";
    out << "  \"mapping\": {\"ate_rmse_m\": " << num(m.ate_rmse_m) << ", \"rpe_1s_m\": " << num(m.rpe_1s_m)
        << ", \"rpe_1s_deg\": " << num(m.rpe_1s_deg) << ", \"map_median_err_m\": " << num(m.map_median_err_m)
        << ", \"map_within_1cm\": " << num(m.map_within_1cm) << ", \"map_points\": " << m.map_points
        << ", \"dense_points\": " << m.dense_points << ", \"dense_median_err_m\": " << num(m.dense_median_err_m)
        << ", \"frames\": " << m.frames << ", \"frames_lost\": " << m.frames_lost << ", \"keyframes\": " << m.keyframes
        << "},\n";
    out << "  \"planning\": {\"footpoint_rmse_m\": " << num(m.footpoint_rmse_m)
        << ", \"normal_mean_err_deg\": " << num(m.normal_mean_err_deg) << ", \"ok_fraction\": " << num(m.ok_fraction)
        << ", \"from_dense\": " << m.footpoints_from_dense << ", \"bridged\": " << m.footpoints_bridged
        << "},\n";
    out << "  \"interaction\": {\"force_rmse_N\": " << num(m.force_rmse_N) << ", \"contact_fraction\": "
        << num(m.contact_fraction) << ", \"path_rmse_m\": " << num(m.path_rmse_m) << ", \"tank_min_J\": "
        << num(m.tank_min_J) << ", \"first_touch_peak_N\": " << num(m.first_touch_peak_N)
        << ", \"force_settle_s\": " << num(m.force_settle_s) << ", \"contact_losses\": " << m.contact_losses
        << ", \"energy_balance_drift_J\": " << num(m.energy_balance_drift_J) << "},\n";
    out << "  \"state\": {\"position_rmse_m\": " << num(m.state_position_rmse_m) << ", \"attitude_rmse_deg\": "
        << num(m.state_attitude_rmse_deg) << ", \"camera_frames\": " << m.camera_frames << "},\n";
    if (!plant.exact()) write_plant(out, scenario, plant);
    out << "  \"timing\": {\"wall_s\": " << num(m.wall_s) << ", \"sim_s\": " << num(m.sim_s) << "}\n}\n";
  });
}

}  // namespace vbic::scenario::detail
