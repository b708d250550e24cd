#include "vbic/autonomy/default_gains.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace vbic::autonomy {
namespace {

// Damping that gives each axis the damping ratio ζ for its stiffness and inertia: 2 ζ √(k m).
// The translational spring acts at the tool tip, a lever ℓ from the centre of mass, so turning
// the body about axis i also stretches it: the body's rotational stiffness about i is
// K_o,i + Σ_j K_t,j (ℓ × e_j)_i² (j ≠ i), which the rotational damping must match.
Eigen::Matrix<double, 6, 6> damping_for(const robot::MultirotorDescription& robot, const Eigen::Vector3d& k_t,
                                        const Eigen::Vector3d& k_o, double zeta_t, double zeta_o) {
  const Eigen::Vector3d lever = robot.tool.X_BE.translation();
  Eigen::Matrix<double, 6, 1> d;
  for (int i = 0; i < 3; ++i) {
    double k_rot = k_o[i];
    for (int j = 0; j < 3; ++j) k_rot += k_t[j] * std::pow(lever.cross(Eigen::Vector3d::Unit(j))[i], 2);
    d[i] = 2.0 * zeta_o * std::sqrt(k_rot * robot.inertia_B(i, i));
    d[3 + i] = 2.0 * zeta_t * std::sqrt(k_t[i] * robot.mass_kg);
  }
  return d.asDiagonal();
}

void validate(const GainChoice& c) {
  const std::pair<double, const char*> fields[] = {{c.translational_N_per_m, "translational_N_per_m"},
                                                   {c.rotational_N_m_per_rad, "rotational_N_m_per_rad"},
                                                   {c.damping_ratio, "damping_ratio"},
                                                   {c.normal_N_per_m, "normal_N_per_m"},
                                                   {c.tangential_N_per_m, "tangential_N_per_m"},
                                                   {c.interaction_damping_ratio, "interaction_damping_ratio"}};
  for (const auto& [v, name] : fields) {
    if (!(std::isfinite(v) && v >= 0)) {
      throw std::invalid_argument(std::string("GainChoice: ") + name + " must be finite and >= 0, got " + std::to_string(v));
    }
  }
}

control::ImpedanceGains base(const robot::MultirotorDescription& robot, const GainChoice& c) {
  robot.validate();
  validate(c);
  control::ImpedanceGains g;
  g.mass_kg = robot.mass_kg;
  g.X_BE = robot.tool.X_BE;
  return g;
}

}  // namespace

control::ImpedanceGains free_flight_gains(const robot::MultirotorDescription& robot, const GainChoice& c) {
  control::ImpedanceGains g = base(robot, c);
  const Eigen::Vector3d k_t = Eigen::Vector3d::Constant(c.translational_N_per_m);
  const Eigen::Vector3d k_o = Eigen::Vector3d::Constant(c.rotational_N_m_per_rad);
  g.stiffness = control::SpringStiffness::diagonal(k_t, k_o);
  g.damping = damping_for(robot, k_t, k_o, c.damping_ratio, c.damping_ratio);
  g.validate();
  return g;
}

control::ImpedanceGains interaction_gains(const robot::MultirotorDescription& robot, const GainChoice& c) {
  control::ImpedanceGains g = base(robot, c);
  const Eigen::Vector3d k_t(c.normal_N_per_m, c.tangential_N_per_m, c.tangential_N_per_m);
  const Eigen::Vector3d k_o = Eigen::Vector3d::Constant(c.rotational_N_m_per_rad);
  g.stiffness = control::SpringStiffness::diagonal(k_t, k_o);
  g.damping = damping_for(robot, k_t, k_o, c.interaction_damping_ratio, c.damping_ratio);
  g.damp_relative_to_setpoint = true;
  g.validate();
  return g;
}

double normal_stiffness_N_per_m(const control::ImpedanceGains& gains) {
  gains.validate();
  return gains.stiffness.K_t(0, 0);
}

}  // namespace vbic::autonomy
