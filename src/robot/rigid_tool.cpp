#include "vbic/robot/rigid_tool.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace vbic::robot {

void RigidTool::validate() const {
  if (!X_BE.matrix().allFinite() || !geometry::is_rotation(Eigen::Matrix3d(X_BE.linear()))) {
    throw std::invalid_argument("RigidTool: X_BE must be a finite rigid motion");
  }
  if (!(std::isfinite(tip_radius_m) && tip_radius_m > 0)) {
    throw std::invalid_argument("RigidTool: tip_radius_m must be finite and > 0, got " + std::to_string(tip_radius_m));
  }
}

RigidTool make_forward_boom(double length_m, double tip_radius_m) {
  if (!(std::isfinite(length_m) && length_m > 0)) {
    throw std::invalid_argument("make_forward_boom: length_m must be finite and > 0, got " + std::to_string(length_m));
  }
  RigidTool tool;
  tool.X_BE.translation() = Eigen::Vector3d(length_m, 0.0, 0.0);
  tool.tip_radius_m = tip_radius_m;
  tool.validate();
  return tool;
}

}  // namespace vbic::robot
