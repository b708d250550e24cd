#include "vbic/autonomy/map_phase.hpp"

#include "vbic/geometry/pose_mean.hpp"

#include <cstdio>

namespace vbic::autonomy {

MapOutcome build_map(MissionFlight& flight) {
  flight.set_phase(MissionPhase::mapping);
  const double t0 = flight.time_s();
  perception::MappingSession& mapping = flight.mapping();
  MapOutcome out;
  MapProducts& map = out.map;
  map.summary = mapping.finish();
  if (!map.summary.ok || !flight.X_WM()) {
    flight.observer().on_map(map);
    flight.report({MissionPhase::mapping, PhaseStatus::mapping_failed, map.summary.message, t0, t0});
    out.failure = PhaseFailure{PhaseStatus::mapping_failed, "global bundle adjustment: " + map.summary.message};
    return out;
  }
  map.trajectory_M = mapping.trajectory();
  // The map frame in W. Flown on motion capture, it is registered on every tracked scan frame,
  // as the mean of X_WC_believed · X_MC⁻¹: anchored on the first frame alone, the motion
  // capture's 1 mrad of attitude noise tilted a map 1.2 m away by about a millimetre. Flown on
  // vision it stays where the estimate put the first camera, since the estimate has been
  // corrected in that frame all along.
  if (!flight.visual()) {
    const std::vector<FrameRecord>& frames = flight.frames();
    std::vector<geometry::Posed> X_WM_samples;
    for (std::size_t k = 0; k < frames.size() && k < map.trajectory_M.size(); ++k) {
      if (map.trajectory_M[k].status != perception::TrackingStatus::ok) continue;
      X_WM_samples.push_back(frames[k].X_WC_believed * geometry::inverse(map.trajectory_M[k].X_MC));
    }
    if (!X_WM_samples.empty()) flight.set_X_WM(geometry::chordal_mean(X_WM_samples));
  }
  map.X_WM = *flight.X_WM();
  map.registered = true;
  map.points_W = mapping.map_points();
  for (perception::MappedPoint& p : map.points_W) {
    p.p_M = map.X_WM * p.p_M;  // written in W, where the curve is given
    p.view_direction_M = map.X_WM.linear() * p.view_direction_M;
    map.map_W.points.push_back(p.p_M);
  }
  // Stereo (or depth) points of every keyframe at its bundle-adjusted pose, fused in voxels: the
  // sparse feature map clusters on the texture's marks and leaves holes, which this fills.
  if (flight.params().dense_cloud) {
    const geometry::PointCloud dense_M = mapping.dense_cloud_M();
    map.dense_W.points.reserve(dense_M.size());
    for (const Eigen::Vector3d& p : dense_M.points) map.dense_W.points.push_back(map.X_WM * p);
  }
  flight.observer().on_map(map);
  char line[160];
  std::snprintf(line, sizeof line, "%zu points, %d keyframes; dense %zu points", map.points_W.size(), map.summary.keyframes,
                map.dense_W.size());
  flight.report({MissionPhase::mapping, PhaseStatus::ok, line, t0, flight.time_s()});
  return out;
}

}  // namespace vbic::autonomy
