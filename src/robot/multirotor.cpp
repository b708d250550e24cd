#include "vbic/robot/multirotor.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace vbic::robot {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("MultirotorDescription: " + what);
}

}  // namespace

void MultirotorDescription::validate() const {
  require(std::isfinite(mass_kg) && mass_kg > 0, "mass_kg must be finite and > 0, got " + std::to_string(mass_kg));
  require(inertia_B.allFinite() && (inertia_B - inertia_B.transpose()).norm() < 1e-12 * (1 + inertia_B.norm()),
          "inertia_B must be finite and symmetric");
  require(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia_B).eigenvalues()[0] > 0,
          "inertia_B must be positive definite");
  require(!rotors.empty(), "expected at least one rotor, got none");
  for (std::size_t i = 0; i < rotors.size(); ++i) {
    const auto& r = rotors[i];
    const std::string at = "rotor " + std::to_string(i) + ": ";
    require(r.p_BR.allFinite(), at + "p_BR must be finite");
    require(r.n_B.allFinite() && std::abs(r.n_B.norm() - 1.0) < 1e-9, at + "n_B must be a unit vector");
    require(r.spin == 1 || r.spin == -1, at + "spin must be +1 or -1, got " + std::to_string(r.spin));
  }
  require(std::isfinite(drag_to_thrust_m) && drag_to_thrust_m >= 0, "drag_to_thrust_m must be finite and >= 0");
  require(std::isfinite(thrust_coefficient) && thrust_coefficient > 0, "thrust_coefficient must be finite and > 0");
  require(std::isfinite(min_thrust_N) && std::isfinite(max_thrust_N) && 0 <= min_thrust_N && min_thrust_N < max_thrust_N,
          "expected 0 <= min_thrust_N < max_thrust_N, got " + std::to_string(min_thrust_N) + ", " +
              std::to_string(max_thrust_N));
  require(std::isfinite(motor_time_constant_s) && motor_time_constant_s >= 0, "motor_time_constant_s must be >= 0");
  tool.validate();
}

MultirotorDescription make_tilted_hexarotor(const TiltedHexarotorParams& p) {
  if (!(std::isfinite(p.arm_length_m) && p.arm_length_m > 0)) {
    throw std::invalid_argument("TiltedHexarotorParams: arm_length_m must be finite and > 0");
  }
  if (!(std::isfinite(p.tilt_deg) && std::abs(p.tilt_deg) < 90)) {
    throw std::invalid_argument("TiltedHexarotorParams: tilt_deg must be in (-90, 90)");
  }
  if (!std::isfinite(p.first_arm_deg)) {
    throw std::invalid_argument("TiltedHexarotorParams: first_arm_deg must be finite, got " + std::to_string(p.first_arm_deg));
  }
  MultirotorDescription d;
  d.mass_kg = p.mass_kg;
  d.inertia_B = p.inertia_diag_kg_m2.asDiagonal();
  d.drag_to_thrust_m = p.drag_to_thrust_m;
  d.thrust_coefficient = p.thrust_coefficient;
  d.min_thrust_N = 0.0;
  d.max_thrust_N = p.max_thrust_N;
  d.motor_time_constant_s = p.motor_time_constant_s;
  d.tool = make_forward_boom(p.tool_length_m, p.tool_tip_radius_m);
  const double deg = std::numbers::pi / 180.0;
  for (int i = 0; i < 6; ++i) {
    const double a = (p.first_arm_deg + 60.0 * i) * deg;
    const Eigen::Vector3d arm(std::cos(a), std::sin(a), 0.0);
    const double sign = (i % 2 == 0) ? 1.0 : -1.0;  // tilt and spin alternate around the hub
    Rotor r;
    r.p_BR = p.arm_length_m * arm;
    r.n_B = Eigen::AngleAxisd(sign * p.tilt_deg * deg, arm) * Eigen::Vector3d::UnitZ();
    r.spin = i % 2 == 0 ? 1 : -1;
    d.rotors.push_back(r);
  }
  d.validate();
  return d;
}

Eigen::Matrix<double, 6, Eigen::Dynamic> wrench_map(const MultirotorDescription& robot) {
  robot.validate();
  Eigen::Matrix<double, 6, Eigen::Dynamic> M(6, static_cast<Eigen::Index>(robot.rotors.size()));
  for (std::size_t i = 0; i < robot.rotors.size(); ++i) {
    const Rotor& r = robot.rotors[i];
    M.col(static_cast<Eigen::Index>(i)) << r.p_BR.cross(r.n_B) - r.spin * robot.drag_to_thrust_m * r.n_B, r.n_B;
  }
  return M;
}

}  // namespace vbic::robot
