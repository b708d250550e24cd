#pragma once
/// \file
/// The autonomous scan (the paper flew it by hand, Sec. IV-B): from the target's rough bounding
/// box alone, an arc of viewpoints around it at a safe standoff, facing its centre, in one or
/// more horizontal passes swept back and forth (boustrophedon). The vehicle flies level (full
/// actuation lets it keep the camera's attitude while it translates).

#include "vbic/geometry/se3.hpp"
#include "vbic/autonomy/setpoint_ramp.hpp"

#include <Eigen/Core>

#include <vector>

namespace vbic::autonomy {

struct ScanParams {
  double standoff_m = 1.0;    ///< camera distance to the box's nearest side
  double arc_deg = 90.0;      ///< centred on the side the vehicle starts from
  int passes = 2;             ///< heights spread over the middle 70 % of the box's height
  double speed_mps = 0.15;
  double angular_speed_radps = 0.3;
  double min_height_m = 0.4;  ///< no viewpoint lower than this above the ground
  double waypoint_spacing_deg = 5.0;

  /// Throws std::invalid_argument naming the first bad field: a standoff, speed or spacing that
  /// is not finite and > 0 (standoff at most 1e6 m), arc_deg outside (0, 360], passes outside
  /// [1, 1000], more than 100000 viewpoints in all, a min_height_m not finite within ±1e6 m.
  void validate() const;
};

struct ScanPlan {
  std::vector<geometry::Posed> X_WB;  ///< viewpoints of the body, in flight order
  planning::SetpointSource source;              ///< D = X_WB X_BE moving through them
  double duration_s = 0;
};

/// The scan for a box (centre, full size) seen from `p_W_start`'s side, for a vehicle whose
/// camera is mounted at X_BC and tool at X_BE. Throws std::invalid_argument for a degenerate
/// box, invalid parameters, a start inside the box's footprint, positions not finite within
/// ±1e6 m, or mounts that are not finite rigid motions.
[[nodiscard]] ScanPlan plan_scan(const Eigen::Vector3d& box_centre_W, const Eigen::Vector3d& box_size,
                                 const Eigen::Vector3d& p_W_start, const geometry::Posed& X_BC,
                                 const geometry::Posed& X_BE, const ScanParams& params);

/// Chains ramps through `X_WD` poses (≥ 2) at the given speeds; the source holds the last.
/// Throws std::invalid_argument for fewer than 2 poses or what make_setpoint_ramp rejects.
[[nodiscard]] SetpointRamp chain_ramps(const std::vector<geometry::Posed>& X_WD, double speed_mps,
                                       double angular_speed_radps);

}  // namespace vbic::autonomy
