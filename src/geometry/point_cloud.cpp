#include "vbic/geometry/point_cloud.hpp"

#include <sstream>
#include <stdexcept>
#include <string>

namespace vbic::geometry {

void validate_point_cloud(const PointCloud& cloud, const char* what) {
  if (cloud.empty()) {
    throw std::invalid_argument(std::string(what) + ": expected at least one point, got an empty cloud");
  }
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3d& p = cloud.points[i];
    if (!p.allFinite()) {
      throw std::invalid_argument(std::string(what) + ": point " + std::to_string(i) +
                                  " has a non-finite coordinate (NaN or inf); expected finite x, y, z");
    }
    if (p.cwiseAbs().maxCoeff() > kMaxCoordinate_m) {
      std::ostringstream text;
      text << what << ": point " << i << " (" << p.x() << ", " << p.y() << ", " << p.z()
           << ") is beyond the coordinate bound; expected |x|, |y|, |z| <= " << kMaxCoordinate_m << " m";
      throw std::invalid_argument(text.str());
    }
  }
}

Bounds3 bounds_of(const PointCloud& cloud) {
  if (cloud.empty()) throw std::invalid_argument("bounds_of: expected a non-empty cloud");
  Bounds3 b{cloud.points.front(), cloud.points.front()};
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3d& p = cloud.points[i];
    // min/max of a NaN is no bound at all: say so instead of returning one.
    if (!p.allFinite()) {
      throw std::invalid_argument("bounds_of: point " + std::to_string(i) + " has a non-finite coordinate");
    }
    b.min = b.min.cwiseMin(p);
    b.max = b.max.cwiseMax(p);
  }
  return b;
}

}  // namespace vbic::geometry
