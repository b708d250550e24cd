#pragma once
// Mission parameters that validate, for tests that build a mission (or one of its phases) in code.
#include "vbic/autonomy/mission_params.hpp"

#include <numbers>

namespace vbic::testing {

inline autonomy::MissionParams valid_mission_params() {
  autonomy::MissionParams p;
  p.camera.calibration.intrinsics = geometry::PinholeIntrinsics::from_horizontal_fov(640, 480, 66.0 * std::numbers::pi / 180.0);
  p.camera.calibration.baseline_m = 0.061;
  p.camera.X_BC.translation() = Eigen::Vector3d(0.15, 0, 0.08);
  p.camera.X_BC.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // looking along +x_B
  p.X_WB_start.translation() = Eigen::Vector3d(0, 0, 1.5);
  p.box_centre_W = Eigen::Vector3d(1.2, 0, 1.5);
  p.box_size = Eigen::Vector3d(0.4, 1.0, 1.0);
  p.curve.spec = planning::parse_curve_spec("line:length=0.2");
  p.curve.origin_W = Eigen::Vector3d(0.5, 0, 1.5);
  p.curve.direction_W = Eigen::Vector3d::UnitX();
  p.curve.samples = 21;
  return p;
}

}  // namespace vbic::testing
