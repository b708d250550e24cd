#include "vbic/sim/plant_deviation.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

namespace vbic::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kMaxOffset_m = 0.1;
constexpr double kMaxTilt_deg = 10.0;
constexpr double kMaxRelative = 0.5;

std::string text(double v) { return std::to_string(v); }

void check_scale(double v, const std::string& what) {
  if (!(std::isfinite(v) && v >= 0.5 && v <= 2.0)) {
    throw std::invalid_argument("PlantDeviation: " + what + " must be in [0.5, 2], got " + text(v));
  }
}

void check_offset(const Eigen::Vector3d& p, const std::string& what) {
  if (!(p.allFinite() && p.norm() <= kMaxOffset_m)) {
    throw std::invalid_argument("PlantDeviation: " + what + " must be finite and at most 0.1 m long, got " +
                                text(p.norm()) + " m");
  }
}

void check_limit(double v, const std::string& what) {
  if (!(std::isfinite(v) && v >= 0)) throw std::invalid_argument("PlantDeviation: " + what + " must be finite and >= 0, got " + text(v));
}

// A uniform number in [0, 1) from the top 53 bits: the same on every standard library.
double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
double symmetric(std::mt19937_64& rng) { return 2.0 * uniform(rng) - 1.0; }

// A point uniform in the ball of radius r; always three draws.
Eigen::Vector3d in_ball(std::mt19937_64& rng, double r) {
  const double z = symmetric(rng), phi = 2.0 * std::numbers::pi * uniform(rng), radius = r * std::cbrt(uniform(rng));
  const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
  return radius * Eigen::Vector3d(s * std::cos(phi), s * std::sin(phi), z);
}

}  // namespace

bool PlantDeviation::exact() const {
  for (const RotorDeviation& r : rotors) {
    if (!(r.p_offset_B.isZero(0) && r.tilt_B.isZero(0) && r.thrust_scale == 1 && r.drag_scale == 1 &&
          r.time_constant_scale == 1)) {
      return false;
    }
  }
  return mass_scale == 1 && (inertia_scale.array() == 1).all() && com_offset_B.isZero(0) && idle_thrust_N == 0 &&
         max_thrust_N == 0 && max_thrust_rate_N_per_s == 0;
}

void PlantDeviation::validate(const robot::MultirotorDescription& robot) const {
  robot.validate();
  check_scale(mass_scale, "mass_scale");
  for (int i = 0; i < 3; ++i) check_scale(inertia_scale[i], "inertia_scale[" + std::to_string(i) + "]");
  check_offset(com_offset_B, "com_offset_B");
  if (!rotors.empty() && rotors.size() != robot.rotors.size()) {
    throw std::invalid_argument("PlantDeviation: rotors must be empty or one per rotor: expected " +
                                std::to_string(robot.rotors.size()) + ", got " + std::to_string(rotors.size()));
  }
  for (std::size_t i = 0; i < rotors.size(); ++i) {
    const RotorDeviation& r = rotors[i];
    const std::string at = "rotors[" + std::to_string(i) + "].";
    check_offset(r.p_offset_B, at + "p_offset_B");
    if (!(r.tilt_B.allFinite() && r.tilt_B.norm() <= kMaxTilt_deg * kDeg)) {
      throw std::invalid_argument("PlantDeviation: " + at + "tilt_B must be finite and at most 10° long");
    }
    check_scale(r.thrust_scale, at + "thrust_scale");
    check_scale(r.drag_scale, at + "drag_scale");
    check_scale(r.time_constant_scale, at + "time_constant_scale");
  }
  check_limit(idle_thrust_N, "idle_thrust_N");
  check_limit(max_thrust_N, "max_thrust_N");
  check_limit(max_thrust_rate_N_per_s, "max_thrust_rate_N_per_s");
  const double lo = std::max(robot.min_thrust_N, idle_thrust_N);
  const double hi = max_thrust_N > 0 ? std::min(robot.max_thrust_N, max_thrust_N) : robot.max_thrust_N;
  if (!(lo < hi)) {
    throw std::invalid_argument("PlantDeviation: the idle thrust " + text(lo) + " N must stay below the top speed's " +
                                text(hi) + " N");
  }
}

bool PlantTolerances::exact() const {
  return mass == 0 && inertia == 0 && com_offset_m == 0 && rotor_tilt_deg == 0 && rotor_position_m == 0 &&
         thrust_coefficient == 0 && drag_coefficient == 0 && motor_time_constant == 0 && idle_thrust_N == 0 &&
         max_thrust_N == 0 && max_thrust_rate_N_per_s == 0;
}

void PlantTolerances::validate() const {
  auto ranged = [](double v, double hi, const char* what, const char* unit) {
    if (!(std::isfinite(v) && v >= 0 && v <= hi)) {
      throw std::invalid_argument(std::string("PlantTolerances: ") + what + " must be in [0, " + text(hi) + "]" + unit +
                                  ", got " + text(v));
    }
  };
  ranged(mass, kMaxRelative, "mass", "");
  ranged(inertia, kMaxRelative, "inertia", "");
  ranged(com_offset_m, kMaxOffset_m, "com_offset_m", " m");
  ranged(rotor_tilt_deg, kMaxTilt_deg, "rotor_tilt_deg", "°");
  ranged(rotor_position_m, kMaxOffset_m, "rotor_position_m", " m");
  ranged(thrust_coefficient, kMaxRelative, "thrust_coefficient", "");
  ranged(drag_coefficient, kMaxRelative, "drag_coefficient", "");
  ranged(motor_time_constant, kMaxRelative, "motor_time_constant", "");
  ranged(idle_thrust_N, 1e6, "idle_thrust_N", " N");
  ranged(max_thrust_N, 1e6, "max_thrust_N", " N");
  ranged(max_thrust_rate_N_per_s, 1e9, "max_thrust_rate_N_per_s", " N/s");
}

PlantDeviation draw_plant_deviation(const PlantTolerances& tol, const robot::MultirotorDescription& robot,
                                    std::uint64_t seed) {
  tol.validate();
  robot.validate();
  PlantDeviation d;
  d.idle_thrust_N = tol.idle_thrust_N;
  d.max_thrust_N = tol.max_thrust_N;
  d.max_thrust_rate_N_per_s = tol.max_thrust_rate_N_per_s;
  if (tol.exact()) return d;
  // Its own generator, so that the plant's draw shares nothing with the sensors' and the wind's.
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32), 0x706c616eu};
  std::mt19937_64 rng(seq);
  // Every quantity is drawn whatever its tolerance, in a fixed order; a tolerance of 0 keeps the
  // exact default (not 1 + 0 · u, which is 1 as well, but says it plainly).
  auto relative = [&](double t) {
    const double u = symmetric(rng);
    return t > 0 ? 1.0 + t * u : 1.0;
  };
  d.mass_scale = relative(tol.mass);
  for (int i = 0; i < 3; ++i) d.inertia_scale[i] = relative(tol.inertia);
  const Eigen::Vector3d com = in_ball(rng, tol.com_offset_m);
  if (tol.com_offset_m > 0) d.com_offset_B = com;
  d.rotors.resize(robot.rotors.size());
  for (std::size_t i = 0; i < robot.rotors.size(); ++i) {
    RotorDeviation& r = d.rotors[i];
    const Eigen::Vector3d& n = robot.rotors[i].n_B;
    const double angle = tol.rotor_tilt_deg * kDeg * symmetric(rng), psi = 2.0 * std::numbers::pi * uniform(rng);
    const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
    if (tol.rotor_tilt_deg > 0) r.tilt_B = angle * (std::cos(psi) * u + std::sin(psi) * v);
    const Eigen::Vector3d p = in_ball(rng, tol.rotor_position_m);
    if (tol.rotor_position_m > 0) r.p_offset_B = p;
    r.thrust_scale = relative(tol.thrust_coefficient);
    r.drag_scale = relative(tol.drag_coefficient);
    r.time_constant_scale = relative(tol.motor_time_constant);
  }
  return d;
}

Eigen::Matrix<double, 6, Eigen::Dynamic> true_wrench_map(const robot::MultirotorDescription& robot,
                                                         const PlantDeviation& d) {
  d.validate(robot);
  if (d.exact()) return robot::wrench_map(robot);
  const auto n = static_cast<Eigen::Index>(robot.rotors.size());
  Eigen::Matrix<double, 6, Eigen::Dynamic> M(6, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const robot::Rotor& rotor = robot.rotors[static_cast<std::size_t>(i)];
    const RotorDeviation r = d.rotors.empty() ? RotorDeviation{} : d.rotors[static_cast<std::size_t>(i)];
    Eigen::Vector3d axis = rotor.n_B;
    if (r.tilt_B.norm() > 0) axis = (Eigen::AngleAxisd(r.tilt_B.norm(), r.tilt_B.normalized()) * axis).normalized();
    const Eigen::Vector3d p_CR = rotor.p_BR + r.p_offset_B - d.com_offset_B;  // about the true centre of mass
    const double c = robot.drag_to_thrust_m * r.drag_scale;
    M.col(i) << p_CR.cross(axis) - rotor.spin * c * axis, axis;
    M.col(i) *= r.thrust_scale;
  }
  return M;
}

}  // namespace vbic::sim
