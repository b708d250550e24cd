#include "vbic/io/footpoint_ply.hpp"

#include "vbic/geometry/point_cloud.hpp"
#include "vbic/io/atomic_file.hpp"

#include <cmath>
#include <cstdint>
#include <numbers>
#include <ostream>
#include <stdexcept>
#include <string>

namespace vbic::io {

void write_footpoints_ply(const std::filesystem::path& path, const std::vector<planning::Footpoint>& footpoints) {
  std::size_t vertices = 0;
  for (std::size_t k = 0; k < footpoints.size(); ++k) {
    const Eigen::Vector3d& p = footpoints[k].p_WF;
    if (!p.allFinite()) continue;
    if (p.cwiseAbs().maxCoeff() > geometry::kMaxCoordinate_m) {
      throw std::invalid_argument("write_footpoints_ply: '" + path.string() + "': footpoint " + std::to_string(k) +
                                  " lies beyond ±1e6 m (geometry::kMaxCoordinate_m)");
    }
    ++vertices;
  }
  write_file_atomically(path, [&](std::ostream& out) {
    out << "ply\nformat binary_little_endian 1.0\ncomment written by vbic: the plan's footpoints (status: 0 ok, 1 miss, 2 "
           "hole, 3 edge, 4 grazing, 5 too_few_points, 6 no_convergence)\nelement vertex "
        << vertices
        << "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
           "property int sample\nproperty uchar status\nproperty float normal_sigma_deg\nend_header\n";
    for (std::size_t k = 0; k < footpoints.size(); ++k) {
      const planning::Footpoint& f = footpoints[k];
      if (!f.p_WF.allFinite()) continue;
      const Eigen::Vector3d n = f.n_WF.allFinite() ? f.n_WF : Eigen::Vector3d::Zero();
      const float xyz_n[6] = {static_cast<float>(f.p_WF.x()), static_cast<float>(f.p_WF.y()), static_cast<float>(f.p_WF.z()),
                              static_cast<float>(n.x()),      static_cast<float>(n.y()),      static_cast<float>(n.z())};
      const auto sample = static_cast<std::int32_t>(k);
      const auto status = static_cast<std::uint8_t>(f.status);
      const float sigma_deg = static_cast<float>(f.normal_sigma_rad * 180.0 / std::numbers::pi);
      out.write(reinterpret_cast<const char*>(xyz_n), sizeof xyz_n);
      out.write(reinterpret_cast<const char*>(&sample), sizeof sample);
      out.write(reinterpret_cast<const char*>(&status), sizeof status);
      out.write(reinterpret_cast<const char*>(&sigma_deg), sizeof sigma_deg);
    }
  });
}

}  // namespace vbic::io
