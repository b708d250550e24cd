#include "vbic/control/impedance_controller.hpp"

#include "vbic/geometry/point_cloud.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace vbic::control {

void ImpedanceGains::validate() const {
  stiffness.validate();
  if (!damping.allFinite() || (damping - damping.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (1 + damping.norm())) {
    throw std::invalid_argument("ImpedanceGains: damping must be finite and symmetric");
  }
  if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>>(damping).eigenvalues()[0] < -1e-9 * (1 + damping.norm())) {
    throw std::invalid_argument("ImpedanceGains: damping must be positive semi-definite");
  }
  if (!(std::isfinite(mass_kg) && mass_kg > 0)) {
    throw std::invalid_argument("ImpedanceGains: mass_kg must be finite and > 0, got " + std::to_string(mass_kg));
  }
  if (!(std::isfinite(gravity_mps2) && gravity_mps2 >= 0)) throw std::invalid_argument("ImpedanceGains: gravity must be >= 0");
  if (!X_BE.matrix().allFinite() || !geometry::is_rotation(Eigen::Matrix3d(X_BE.linear()), 1e-6)) {
    throw std::invalid_argument("ImpedanceGains: X_BE must be a finite rigid motion");
  }
}

ImpedanceCommand impedance_wrench(const geometry::Posed& X_WB, const geometry::Twistd& V_B, const geometry::Posed& X_WD,
                                  const geometry::Twistd& V_D, const ImpedanceGains& gains) {
  gains.validate();
  if (!X_WB.matrix().allFinite() || !X_WD.matrix().allFinite() || !V_B.allFinite() || !V_D.allFinite()) {
    throw std::invalid_argument("impedance_wrench: the state and the setpoint must be finite");
  }
  // A drifted, non-orthonormal rotation gives a wrench that derives from no potential.
  if (!geometry::is_rotation(Eigen::Matrix3d(X_WB.linear()), 1e-6) || !geometry::is_rotation(Eigen::Matrix3d(X_WD.linear()), 1e-6)) {
    throw std::invalid_argument("impedance_wrench: X_WB and X_WD must hold rotations (orthonormal, det +1)");
  }
  // Far beyond any scene, where the spring's energy (quadratic in the offset) overflows.
  for (const auto& [X, name] : {std::pair{&X_WB, "X_WB"}, std::pair{&X_WD, "X_WD"}}) {
    if (X->translation().cwiseAbs().maxCoeff() > geometry::kMaxCoordinate_m) {
      throw std::invalid_argument(std::string("impedance_wrench: ") + name +
                                  " is beyond the coordinate bound; expected |x|, |y|, |z| <= 1e6 m");
    }
  }
  ImpedanceCommand c;
  const geometry::Posed X_WE = X_WB * gains.X_BE;
  c.X_DE = geometry::inverse(X_WD) * X_WE;
  const geometry::Wrenchd W_E = spring_wrench(c.X_DE, gains.stiffness);  // on E, in E
  c.W_spring_B = geometry::change_wrench_frame(geometry::inverse(gains.X_BE), W_E);
  c.W_gravity_B.tail<3>() = X_WB.linear().transpose() * Eigen::Vector3d(0, 0, gains.mass_kg * gains.gravity_mps2);
  // The damper pulls towards the inertial frame, or towards the moving setpoint when asked:
  // then it resists only the motion relative to D (no lag behind a moving setpoint).
  const geometry::Twistd V_ref_B = gains.damp_relative_to_setpoint
                                       ? geometry::change_twist_frame(geometry::Posed(geometry::inverse(X_WB) * X_WD), V_D)
                                       : geometry::Twistd::Zero();
  c.W_damping_B = -gains.damping * (V_B - V_ref_B);
  c.W_B = c.W_spring_B + c.W_gravity_B + c.W_damping_B;
  c.spring_energy_J = spring_energy(c.X_DE, gains.stiffness);
  c.dissipated_W = (V_B - V_ref_B).dot(gains.damping * (V_B - V_ref_B));
  // dV/dt = −W_E · (T_E − Ad_{X_ED} T_D): the second term is what the setpoint's motion adds.
  c.setpoint_power_W = W_E.dot(geometry::change_twist_frame(geometry::inverse(c.X_DE), V_D));
  // V_Bᵀ W_di = −Δᵀ K_d Δ + V_refᵀ W_di (Δ = V_B − V_ref): the second term is the moving
  // reference pushing the body through the damper, energy the dissipation does not account for.
  c.reference_damping_power_W = V_ref_B.dot(c.W_damping_B);
  // Finite inputs of absurd size (a twist of 1e300, a stiffness of 1e300) overflow somewhere;
  // a command with an infinity in it must not reach the allocation or the tank.
  if (!c.W_B.allFinite() || !std::isfinite(c.spring_energy_J) || !std::isfinite(c.dissipated_W) ||
      !std::isfinite(c.setpoint_power_W) || !std::isfinite(c.reference_damping_power_W)) {
    throw std::invalid_argument("impedance_wrench: the command is not finite (it overflows): the state, the "
                                "setpoint's twist or the gains are too large");
  }
  return c;
}

}  // namespace vbic::control
