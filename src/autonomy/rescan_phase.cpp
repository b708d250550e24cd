#include "vbic/autonomy/rescan_phase.hpp"

#include "vbic/perception/dense_cloud.hpp"
#include "vbic/planning/curve_plane.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>

namespace vbic::autonomy {

void rescan_holes(MissionFlight& flight, const std::vector<Eigen::Vector3d>& hole_points_W, MapProducts& map) {
  flight.set_phase(MissionPhase::rescan);
  const double t0 = flight.time_s();
  const MissionParams& params = flight.params();
  const Eigen::Vector3d n = planning::make_curve_plane(params.curve.origin_W, params.curve.direction_W, params.curve.up_W).direction;
  // The camera looks along x_B with the body level: along the projection direction's
  // horizontal part, or (a direction near vertical) the way the vehicle believes it faces now.
  Eigen::Vector3d look(n.x(), n.y(), 0.0);
  if (look.norm() < 0.3) look = flight.believed_X_WB().linear().col(0).cwiseProduct(Eigen::Vector3d(1, 1, 0));
  if (look.norm() < 1e-6) look = Eigen::Vector3d::UnitX();
  look.normalize();
  const Eigen::Matrix3d R_WB = Eigen::AngleAxisd(std::atan2(look.y(), look.x()), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double standoff = 0.6 * params.scan.standoff_m;
  for (const Eigen::Vector3d& p : hole_points_W) {
    // The camera (mounted at X_BC) faces p from `standoff` away.
    const Eigen::Vector3d p_WC = p - standoff * look;
    const geometry::Posed X_WB = geometry::make_pose(R_WB, Eigen::Vector3d(p_WC - R_WB * params.camera.X_BC.translation()));
    const std::size_t before = flight.rescan_views();
    flight.fly_ramp(X_WB * flight.robot().tool.X_BE, params.scan.speed_mps, 1.0);
    // Only the views from the second spent at the viewpoint; those on the way add little.
    flight.keep_last_rescan_views(before, static_cast<std::size_t>(std::ceil(params.camera.rate_hz)));
    if (flight.lost_in_a_row() >= kMaxFramesWithoutPose) break;
  }
  perception::DenseCloudParams dense_params;
  perception::DenseCloudBuilder builder(dense_params);
  const auto views = flight.take_rescan_views();
  for (const auto& [images, X_MC] : views) builder.add(flight.mapping().dense_points_C(images), X_MC);
  const geometry::PointCloud added_M = builder.build();
  for (const Eigen::Vector3d& p : added_M.points) map.dense_W.points.push_back(map.X_WM * p);
  flight.observer().on_dense_extended(map.dense_W, added_M.size());
  char line[160];
  std::snprintf(line, sizeof line, "%zu place(s) looked at from %.2f m: %zu frames used, %zu dense points added",
                hole_points_W.size(), standoff, views.size(), added_M.size());
  flight.report({MissionPhase::rescan, added_M.empty() ? PhaseStatus::nothing_seen : PhaseStatus::ok, line, t0, flight.time_s()});
}

}  // namespace vbic::autonomy
