#include "vbic/planning/curve_plane.hpp"

#include "vbic/geometry/point_cloud.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace vbic::planning {
namespace {

std::string str(const Eigen::Vector3d& v) {
  std::ostringstream out;
  out.precision(10);
  out << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return out.str();
}

}  // namespace

CurvePlane make_curve_plane(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                            const std::optional<Eigen::Vector3d>& up) {
  if (!origin.allFinite() || origin.cwiseAbs().maxCoeff() > geometry::kMaxCoordinate_m) {
    throw std::invalid_argument("make_curve_plane: expected a finite origin within ±1e6 m, got " + str(origin));
  }
  const double length = direction.norm();
  if (!direction.allFinite() || !(length > 0.0) || !std::isfinite(length)) {
    throw std::invalid_argument("make_curve_plane: expected a finite non-zero direction, got " +
                                str(direction));
  }
  const Eigen::Vector3d n = direction / length;
  Eigen::Vector3d u;
  if (up) {
    const double up_length = up->norm();
    if (!up->allFinite() || !(up_length > 0.0) || !std::isfinite(up_length)) {
      throw std::invalid_argument("make_curve_plane: expected a finite non-zero up, got " +
                                  str(*up));
    }
    u = *up / up_length;
  } else {
    // World z is the natural "up" for walls; for a floor or ceiling it is nearly along n.
    u = std::abs(n.z()) > 0.9 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
  }
  const Eigen::Vector3d u_perp = u - u.dot(n) * n;
  if (u_perp.norm() < 1e-6) {
    throw std::invalid_argument("make_curve_plane: expected up not parallel to direction " +
                                str(n) + ", got up " + str(u));
  }
  CurvePlane plane;
  plane.origin = origin;
  plane.direction = n;
  plane.e2 = u_perp.normalized();
  plane.e1 = plane.e2.cross(n);
  return plane;
}

}  // namespace vbic::planning
