#pragma once
/// \file
/// What one phase of the mission hands to the next (autonomy/mission.hpp): the frames the camera
/// took, the map, the contact plan, the touch. Every quantity is the robot's own: estimated,
/// planned or sensed, never the truth.

#include "vbic/autonomy/contact_attitude.hpp"
#include "vbic/autonomy/mission_phase.hpp"
#include "vbic/geometry/point_cloud.hpp"
#include "vbic/geometry/se3.hpp"
#include "vbic/perception/feature_mapper.hpp"
#include "vbic/planning/curve_projection.hpp"
#include "vbic/planning/footpoint.hpp"
#include "vbic/planning/interaction_trajectory.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <optional>
#include <vector>

namespace vbic::autonomy {

/// One camera frame: when, in which phase, where the robot believed the camera was then, and
/// what tracking made of it (updated when its result arrives).
struct FrameRecord {
  double time_s = 0;
  MissionPhase phase = MissionPhase::none;
  geometry::Posed X_WC_believed = geometry::Posed::Identity();
  perception::TrackingStatus status = perception::TrackingStatus::not_initialized;
};

/// The mapping phase's result: the map frame M in W and the map's products, in W.
struct MapProducts {
  perception::MapperSummary summary;
  bool registered = false;  ///< the map frame is placed in W and the rest is filled (else only the summary)
  geometry::Posed X_WM = geometry::Posed::Identity();
  std::vector<perception::TrajectoryPose> trajectory_M;  ///< every frame's estimated pose, in M
  std::vector<perception::MappedPoint> points_W;         ///< the feature map, moved into W
  geometry::PointCloud map_W;                            ///< its positions
  geometry::PointCloud dense_W;                          ///< the keyframes' dense cloud (empty without)
};

/// The plan phase's result: the curve projected onto the map, and (when every footpoint is ok)
/// the interaction trajectory and the attitude chosen inside the wrench envelope.
struct ContactPlan {
  planning::CurveProjection projection;           ///< as projected (projected.csv)
  std::vector<planning::Footpoint> footpoints;    ///< gaps bridged, smoothed: what the slide follows
  int raw_ok = 0;                                 ///< ok footpoints of the projection itself
  int bridged = 0;
  std::optional<std::size_t> first_bad;           ///< the first footpoint not ok after bridging
  std::vector<Eigen::Vector3d> hole_points_W;     ///< where a closer look could fill the holes
  std::vector<Eigen::Vector3d> uncertain_points_W;  ///< where a closer look could make uncertain normals surer
  std::optional<planning::InteractionTrajectory> trajectory;
  std::optional<ContactAttitudePlan> attitude;
};

/// The approach's result: the touch as the force sensor felt it.
struct ContactRecord {
  double touch_s = NAN;        ///< when the force first exceeded the touch threshold
  double surface_shift_m = 0;  ///< where the touch found the surface (believed), along the first normal, from the map's
  double f_d_N = 0;            ///< the first footpoint's desired force
  bool settled = false;        ///< the sensed force stayed within 5 % of f_d before the slide
};

}  // namespace vbic::autonomy
