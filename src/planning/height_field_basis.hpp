#pragma once
// Internal: the quadric height field z = h(x, y) both local surface fits use, in units scaled
// by the ball radius, so that the normal equations stay well conditioned whatever its size.
#include <Eigen/Core>

namespace vbic::planning::detail {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

[[nodiscard]] inline Vec6 basis(double u, double v) { return (Vec6() << 1.0, u, v, u * u, u * v, v * v).finished(); }

}  // namespace vbic::planning::detail
