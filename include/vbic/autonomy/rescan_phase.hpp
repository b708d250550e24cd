#pragma once
/// \file
/// A closer look at the holes the curve fell into, or at the footpoints whose normals are uncertain
/// (ContactPlan::uncertain_points_W): the vehicle flies level to face each along the
/// projection direction at 60 % of the scan's standoff, holds for a second while the camera
/// tracks, and the dense points of those frames (at their tracked poses) join the dense cloud.

#include "vbic/autonomy/mission_flight.hpp"
#include "vbic/autonomy/mission_products.hpp"

#include <Eigen/Core>

#include <vector>

namespace vbic::autonomy {

/// Looks at `hole_points_W` (ContactPlan::hole_points_W, uncertain_points_W) and adds what it sees to map.dense_W.
/// Reports `ok`, or `nothing_seen` when no point was added; the mission goes on either way.
void rescan_holes(MissionFlight& flight, const std::vector<Eigen::Vector3d>& hole_points_W, MapProducts& map);

}  // namespace vbic::autonomy
