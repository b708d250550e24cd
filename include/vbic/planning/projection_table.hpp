#pragma once
/// \file
/// The table of a projection as `vbic project` and `vbic run` write it (projected.csv):
///   k,theta,des_x,des_y,des_z,foot_x,foot_y,foot_z,normal_x,normal_y,normal_z,normal_sigma_deg,status
/// one row per curve sample: its parameter θ, the ray's start in W, the footpoint and its
/// normal in W (nan when there is none), the normal's standard deviation from the noise in
/// degrees (Footpoint::normal_sigma_rad; nan when not known) and the status. Numbers with 9 significant digits.

#include "vbic/planning/footpoint.hpp"

#include <Eigen/Core>

#include <ostream>
#include <vector>

namespace vbic::planning {

/// Throws std::invalid_argument when the three lists differ in size.
void write_projection_table(std::ostream& out, const std::vector<double>& theta,
                            const std::vector<Eigen::Vector3d>& starts_W, const std::vector<Footpoint>& footpoints);

}  // namespace vbic::planning
