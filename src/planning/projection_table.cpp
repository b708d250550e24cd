#include "vbic/planning/projection_table.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>

namespace vbic::planning {
namespace {

std::string number(double v) {
  if (!std::isfinite(v)) return "nan";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

void write_projection_table(std::ostream& out, const std::vector<double>& theta,
                            const std::vector<Eigen::Vector3d>& starts_W, const std::vector<Footpoint>& footpoints) {
  if (theta.size() != starts_W.size() || theta.size() != footpoints.size()) {
    throw std::invalid_argument("write_projection_table: expected as many θ, starts and footpoints, got " +
                                std::to_string(theta.size()) + ", " + std::to_string(starts_W.size()) + ", " +
                                std::to_string(footpoints.size()));
  }
  out << "k,theta,des_x,des_y,des_z,foot_x,foot_y,foot_z,normal_x,normal_y,normal_z,normal_sigma_deg,status\n";
  for (std::size_t k = 0; k < theta.size(); ++k) {
    const Footpoint& f = footpoints[k];
    const Eigen::Vector3d& s = starts_W[k];
    out << k << ',' << number(theta[k]) << ',' << number(s.x()) << ',' << number(s.y()) << ',' << number(s.z()) << ','
        << number(f.p_WF.x()) << ',' << number(f.p_WF.y()) << ',' << number(f.p_WF.z()) << ',' << number(f.n_WF.x())
        << ',' << number(f.n_WF.y()) << ',' << number(f.n_WF.z()) << ','
        << number(f.normal_sigma_rad * 180.0 / std::numbers::pi) << ',' << to_string(f.status) << '\n';
  }
}

}  // namespace vbic::planning
