// The checks of a scenario's values derived from several keys (scenario_rules.hpp).
#include "scenario_rules.hpp"

#include "vbic/planning/curve_plane.hpp"
#include "vbic/planning/curve_sampling.hpp"
#include "vbic/planning/curve_spec.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace vbic::scenario::detail {

std::string shortest(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

std::string vector_text(const Eigen::Vector3d& v) {
  std::ostringstream out;  // (not "[" + std::string: GCC 12 warns falsely of an overlap there)
  out << '[' << v.x() << ", " << v.y() << ", " << v.z() << ']';
  return out.str();
}

// What is derived from several keys, before anything flies: the start outside the box's
// footprint (plan_scan's condition), and a take-off and scan that end in reasonable time.
std::optional<Problem> plant_problem(const ScenarioFile& s) {
  const double top = s.plant.max_thrust_N > 0 ? std::min(s.plant.max_thrust_N, s.robot.max_thrust_N) : s.robot.max_thrust_N;
  if (!(s.plant.idle_thrust_N < top)) {
    return Problem{"plant.idle_thrust_N", "'idle_thrust_N' " + shortest(s.plant.idle_thrust_N) +
                                              " N: expected below the top speed's thrust " + shortest(top) + " N"};
  }
  return std::nullopt;
}

std::optional<Problem> flight_problem(const ScenarioFile& s) {
  const Eigen::Vector2d to_start = (s.robot.start_position_W - s.target.box_centre_W).head<2>();
  const double half_footprint = 0.5 * s.target.box_size.head<2>().norm();
  if (to_start.norm() <= half_footprint) {
    return Problem{"robot.start_position",
                   "'start_position' " + vector_text(s.robot.start_position_W) +
                       " is inside the bounding box's footprint; expected a start more than " + shortest(half_footprint) +
                       " m across from the box's centre " + vector_text(s.target.box_centre_W)};
  }
  // The path, as plan_scan lays it out: to the arc around the box, the arc on every pass,
  // and the climbs between passes (an estimate within a few metres).
  const double radius = s.scan.standoff_m + half_footprint + s.camera.X_BC.translation().x();
  const double arc = s.scan.arc_deg * std::numbers::pi / 180;
  const double path_m = to_start.norm() + radius + std::abs(s.robot.start_position_W.z() - s.target.box_centre_W.z()) +
                        s.scan.passes * arc * radius + s.target.box_size.z();
  const double flight_s = path_m / s.scan.speed_mps;
  if (flight_s > kMaxFlight_s) {
    return Problem{"scan.speed_mps",
                   "the take-off and scan would fly about " + shortest(std::round(path_m)) + " m at scan.speed_mps = " +
                       shortest(s.scan.speed_mps) + " m/s, about " + shortest(std::round(flight_s)) +
                       " s; expected at most " + shortest(kMaxFlight_s) +
                       " s (a faster scan, a start nearer the box or a shorter arc)"};
  }
  return std::nullopt;
}

// The curve, its plane and what is drawn in the world, through planning's own parsers: an
// error found only in the plan phase would come after the whole take-off, scan and mapping.
std::optional<Problem> curve_problem(const ScenarioFile& s) {
  const std::string spec_text = "'spec' '" + s.curve.spec + "': ";
  std::unique_ptr<planning::Curve> curve;
  try {
    const planning::CurveSpec spec = planning::parse_curve_spec(s.curve.spec);
    std::vector<Eigen::Vector2d> polyline;
    if (spec.kind == "polyline") {
      std::filesystem::path p(spec.path);
      if (p.is_relative()) p = s.path.parent_path() / p;  // as the mission resolves it
      std::ifstream in(p);
      if (!in) return Problem{"curve.spec", spec_text + "cannot open the polyline file '" + p.string() + "'"};
      polyline = planning::parse_polyline_csv(in, p.string());
    }
    curve = planning::make_curve(spec, polyline);
  } catch (const std::invalid_argument& e) {
    return Problem{"curve.spec", spec_text + e.what()};
  }
  planning::CurvePlane plane;
  try {
    plane = planning::make_curve_plane(s.curve.origin_W, s.curve.direction_W, s.curve.up_W);
  } catch (const std::invalid_argument& e) {
    return Problem{"curve.up", "'up' " + (s.curve.up_W ? vector_text(*s.curve.up_W) : std::string("(world z)")) +
                                   " and 'direction' " + vector_text(s.curve.direction_W) + " make no curve plane (" +
                                   e.what() + ")"};
  }
  std::vector<planning::CurveSample> samples;
  try {
    samples = planning::sample_by_count(*curve, s.curve.samples);
  } catch (const std::invalid_argument& e) {
    return Problem{"curve.spec", spec_text + "cannot sample it: " + e.what()};
  }
  for (const planning::CurveSample& sample : samples) {
    const Eigen::Vector3d p = plane.to_world(sample.xy);
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kMaxPosition_m) {
      return Problem{"curve.spec", spec_text + "the curve reaches " + vector_text(p) + " in the world; expected within ±" +
                                       shortest(kMaxPosition_m) + " m (a smaller curve)"};
    }
  }
  return std::nullopt;
}

std::string parse_plant_preset(std::string_view name) {
  for (const char* preset : {"exact", "realistic"}) {
    if (name == preset) return preset;
  }
  throw std::invalid_argument("unknown plant preset '" + std::string(name) + "' (expected exact or realistic)");
}

}  // namespace vbic::scenario::detail
