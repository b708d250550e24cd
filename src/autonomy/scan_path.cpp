#include "vbic/autonomy/scan_path.hpp"

#include "vbic/geometry/point_cloud.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace vbic::autonomy {
namespace {
constexpr int kMaxPasses = 1000;
constexpr double kMaxViewpoints = 100000;

void require_bounded(const Eigen::Vector3d& p, const char* what) {
  if (!(p.allFinite() && p.cwiseAbs().maxCoeff() <= geometry::kMaxCoordinate_m)) {
    throw std::invalid_argument(std::string("plan_scan: ") + what + " must be finite, within ±1e6 m");
  }
}

void require_rigid(const geometry::Posed& X, const char* what) {
  if (!X.matrix().allFinite() || !geometry::is_rotation(Eigen::Matrix3d(X.linear()), 1e-6)) {
    throw std::invalid_argument(std::string("plan_scan: ") + what + " must be a finite rigid motion");
  }
  require_bounded(X.translation(), what);
}
}  // namespace

void ScanParams::validate() const {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("ScanParams: " + what); };
  const std::pair<double, const char*> positives[] = {{standoff_m, "standoff_m"},
                                                      {speed_mps, "speed_mps"},
                                                      {angular_speed_radps, "angular_speed_radps"},
                                                      {waypoint_spacing_deg, "waypoint_spacing_deg"}};
  for (const auto& [v, name] : positives) {
    if (!(std::isfinite(v) && v > 0)) fail(std::string(name) + " must be finite and > 0, got " + std::to_string(v));
  }
  if (standoff_m > geometry::kMaxCoordinate_m) fail("standoff_m must be at most 1e6 m, got " + std::to_string(standoff_m));
  if (!(std::isfinite(arc_deg) && arc_deg > 0 && arc_deg <= 360)) fail("arc_deg must be in (0, 360], got " + std::to_string(arc_deg));
  if (passes < 1 || passes > kMaxPasses) fail("passes must be in [1, 1000], got " + std::to_string(passes));
  // The viewpoints are counted as an int, and each becomes a ramp: a 1e-300° spacing would
  // overflow the count (undefined) or fill the memory.
  if (!(passes * (std::ceil(arc_deg / waypoint_spacing_deg) + 1) <= kMaxViewpoints)) {
    fail("waypoint_spacing_deg " + std::to_string(waypoint_spacing_deg) + " over " + std::to_string(arc_deg) + " deg in " +
         std::to_string(passes) + " passes gives more than 100000 viewpoints");
  }
  if (!(std::isfinite(min_height_m) && std::abs(min_height_m) <= geometry::kMaxCoordinate_m)) {
    fail("min_height_m must be finite, within ±1e6 m, got " + std::to_string(min_height_m));
  }
}

SetpointRamp chain_ramps(const std::vector<geometry::Posed>& X_WD, double speed_mps, double angular_speed_radps) {
  if (X_WD.size() < 2) throw std::invalid_argument("chain_ramps: expected at least 2 poses");
  auto legs = std::make_shared<std::vector<SetpointRamp>>();
  auto starts = std::make_shared<std::vector<double>>();
  double t = 0;
  for (std::size_t k = 0; k + 1 < X_WD.size(); ++k) {
    legs->push_back(make_setpoint_ramp(X_WD[k], X_WD[k + 1], speed_mps, angular_speed_radps));
    starts->push_back(t);
    t += legs->back().duration_s;
  }
  SetpointRamp chained;
  chained.duration_s = t;
  chained.source = [legs, starts](double tau) {
    // The leg running at τ (the last one once τ is past the end: it holds its final pose).
    const auto it = std::upper_bound(starts->begin(), starts->end(), tau);
    const std::size_t leg = it == starts->begin() ? 0 : static_cast<std::size_t>(it - starts->begin()) - 1;
    return (*legs)[leg].source(tau - (*starts)[leg]);
  };
  return chained;
}

ScanPlan plan_scan(const Eigen::Vector3d& c, const Eigen::Vector3d& size, const Eigen::Vector3d& p_W_start,
                   const geometry::Posed& X_BC, const geometry::Posed& X_BE, const ScanParams& params) {
  params.validate();
  if (!c.allFinite() || !size.allFinite() || size.minCoeff() <= 0) {
    throw std::invalid_argument("plan_scan: the box needs a finite centre and a size > 0 on every axis");
  }
  require_bounded(c, "the box's centre");
  require_bounded(size, "the box's size");
  require_bounded(p_W_start, "p_W_start");
  require_rigid(X_BC, "X_BC");
  require_rigid(X_BE, "X_BE");
  const Eigen::Vector2d to_start = (p_W_start - c).head<2>();
  const double half_footprint = 0.5 * size.head<2>().norm();
  if (!p_W_start.allFinite() || to_start.norm() <= half_footprint) {
    throw std::invalid_argument("plan_scan: the start must be outside the box's footprint");
  }
  // The camera's distance to the box's centre line: standoff plus the box's half footprint,
  // plus how far ahead of the body the camera sits.
  const double radius = params.standoff_m + half_footprint + X_BC.translation().x();
  const double side = std::atan2(to_start.y(), to_start.x());
  const double arc = params.arc_deg * std::numbers::pi / 180.0;
  const int steps = std::max(1, static_cast<int>(std::ceil(params.arc_deg / params.waypoint_spacing_deg)));

  ScanPlan plan;
  for (int pass = 0; pass < params.passes; ++pass) {
    const double height_fraction = params.passes == 1 ? 0.0 : -0.35 + 0.7 * pass / (params.passes - 1.0);
    const double z = std::max(params.min_height_m, c.z() + height_fraction * size.z() - X_BC.translation().z());
    for (int k = 0; k <= steps; ++k) {
      const double s = pass % 2 == 0 ? double(k) / steps : 1.0 - double(k) / steps;  // back and forth
      const double azimuth = side - 0.5 * arc + s * arc;
      geometry::Posed X_WB = geometry::Posed::Identity();
      // Level, facing the box's centre: x_B points from the viewpoint to the centre line.
      X_WB.linear() = Eigen::AngleAxisd(azimuth + std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      X_WB.translation() = Eigen::Vector3d(c.x() + radius * std::cos(azimuth), c.y() + radius * std::sin(azimuth), z);
      plan.X_WB.push_back(X_WB);
    }
  }
  std::vector<geometry::Posed> X_WD;
  X_WD.reserve(plan.X_WB.size());
  for (const geometry::Posed& X : plan.X_WB) X_WD.push_back(X * X_BE);
  const SetpointRamp chained = chain_ramps(X_WD, params.speed_mps, params.angular_speed_radps);
  plan.source = chained.source;
  plan.duration_s = chained.duration_s;
  return plan;
}

}  // namespace vbic::autonomy
