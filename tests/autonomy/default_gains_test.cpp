// The gains are checked by flying them: the vehicle's rigid body (its mass and inertia, the
// tool's lever) is integrated by RK4 under the wrench the impedance controller computes from
// the gains, after a small step of the setpoint, and the damping ratio is measured from the
// response. Nothing here re-types the gains' formula.
#include "vbic/autonomy/default_gains.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

namespace vbic::autonomy {
namespace {

using geometry::Posed;
using geometry::Twistd;

constexpr double kStep = 1e-3;   // m or rad: small, so the SE(3) spring's geometric nonlinearity is O(1e-6)
constexpr double kDt = 2e-4;     // s: ω h ≤ 0.013 for the stiffest axis (65 rad/s), RK4's error is negligible

// A sampled response of one coordinate q (a body translation along, or rotation about, one
// axis of B) after the setpoint stepped from 0 to kStep.
struct Response {
  std::vector<double> t, q, qdot;
};

// The body held at its centre of mass except for one degree of freedom (axis 0..2: rotation
// about x_B, y_B, z_B; 3..5: translation along them), the generalised force being that
// component of the controller's body wrench. The setpoint is the tool-tip pose the body would
// have at q = kStep: the spring at the tip, seen through the lever, is what restores it.
Response locked_axis_response(const robot::MultirotorDescription& robot, const control::ImpedanceGains& gains, int axis,
                              double duration_s) {
  const bool rotation = axis < 3;
  const Eigen::Vector3d e = Eigen::Vector3d::Unit(axis % 3);
  const double inertia = rotation ? robot.inertia_B(axis, axis) : robot.mass_kg;
  auto body_pose = [&](double q) {
    Posed X = Posed::Identity();
    if (rotation) {
      X.linear() = Eigen::AngleAxisd(q, e).toRotationMatrix();
    } else {
      X.translation() = q * e;
    }
    return X;
  };
  const Posed X_WD = body_pose(kStep) * gains.X_BE;
  auto accel = [&](double q, double qdot) {
    Twistd V_B = Twistd::Zero();
    V_B[axis] = qdot;  // about a fixed axis through B: body twist = q̇ e (CoM still)
    const control::ImpedanceCommand c = control::impedance_wrench(body_pose(q), V_B, X_WD, Twistd::Zero(), gains);
    return (c.W_B[axis] - c.W_gravity_B[axis]) / inertia;
  };
  Response r;
  double q = 0, v = 0;
  const int n = static_cast<int>(duration_s / kDt);
  for (int k = 0; k <= n; ++k) {
    r.t.push_back(k * kDt);
    r.q.push_back(q);
    r.qdot.push_back(v);
    const double a1 = accel(q, v);
    const double a2 = accel(q + 0.5 * kDt * v, v + 0.5 * kDt * a1);
    const double a3 = accel(q + 0.5 * kDt * (v + 0.5 * kDt * a1), v + 0.5 * kDt * a2);
    const double a4 = accel(q + kDt * (v + 0.5 * kDt * a2), v + kDt * a3);
    q += kDt * (v + kDt / 6.0 * (a1 + a2 + a3));
    v += kDt / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4);
  }
  return r;
}

// ζ by identification: least squares of the measured acceleration (central differences of the
// sampled velocity) on (1, q, q̇): q̈ = c0 + c1 q + c2 q̇, so ω² = −c1, 2ζω = −c2. Works for
// any ζ, including critical damping where there is no overshoot to read.
double fitted_damping_ratio(const Response& r) {
  const std::size_t n = r.t.size();
  Eigen::MatrixXd A(static_cast<Eigen::Index>(n - 2), 3);
  Eigen::VectorXd b(static_cast<Eigen::Index>(n - 2));
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const auto row = static_cast<Eigen::Index>(k - 1);
    A.row(row) << 1.0, r.q[k], r.qdot[k];
    b[row] = (r.qdot[k + 1] - r.qdot[k - 1]) / (2 * kDt);
  }
  const Eigen::Vector3d c = A.colPivHouseholderQr().solve(b);
  return -c[2] / (2 * std::sqrt(-c[1]));
}

// ζ from the first overshoot (ζ < 1): starting at rest at −kStep from the setpoint, the first
// extremum of the error is −kStep·exp(−πζ/√(1−ζ²)) on the other side (logarithmic decrement
// over half a period). The extremum is refined by a parabola through the three samples.
double overshoot_damping_ratio(const Response& r) {
  for (std::size_t k = 1; k + 1 < r.q.size(); ++k) {
    if (r.qdot[k] > 0 && r.qdot[k + 1] <= 0) {
      const double e0 = r.q[k - 1] - kStep, e1 = r.q[k] - kStep, e2 = r.q[k + 1] - kStep;
      const double curvature = e0 - 2 * e1 + e2;
      const double peak = e1 - 0.125 * (e2 - e0) * (e2 - e0) / curvature;
      if (peak <= 0) return NAN;  // no overshoot
      const double delta = std::log(kStep / peak);
      return delta / std::sqrt(std::numbers::pi * std::numbers::pi + delta * delta);
    }
  }
  return NAN;
}

double peak_overshoot(const Response& r) {
  return *std::max_element(r.q.begin(), r.q.end()) - kStep;
}

const char* kAxis[6] = {"roll", "pitch", "yaw", "x", "y", "z"};

struct Case {
  std::string name;
  control::ImpedanceGains gains;
  double zeta_rotation, zeta_translation;
};

std::vector<Case> cases(const robot::MultirotorDescription& robot) {
  GainChoice underdamped;  // ζ < 1, so the overshoot can be read as well
  underdamped.damping_ratio = 0.3;
  underdamped.interaction_damping_ratio = 0.5;
  const GainChoice d;
  return {{"free flight", free_flight_gains(robot, d), d.damping_ratio, d.damping_ratio},
          {"interaction", interaction_gains(robot, d), d.damping_ratio, d.interaction_damping_ratio},
          {"free flight, ζ 0.3", free_flight_gains(robot, underdamped), 0.3, 0.3},
          {"interaction, ζ 0.3/0.5", interaction_gains(robot, underdamped), 0.3, 0.5}};
}

// Per axis, with the rest of the body held (the model the gains are chosen for: the rotational
// axes see the tool's spring through the 0.55 m lever). Measured when written: every ζ within
// 2e-6 of the chosen one by the fit and 1e-6 by the overshoot.
TEST(DefaultGains, DampingGivesTheChosenRatioIncludingTheToolsLever) {
  const robot::MultirotorDescription robot = robot::make_tilted_hexarotor();
  for (const Case& c : cases(robot)) {
    for (int axis = 0; axis < 6; ++axis) {
      SCOPED_TRACE(c.name + ", " + kAxis[axis]);
      const double chosen = axis < 3 ? c.zeta_rotation : c.zeta_translation;
      const Response r = locked_axis_response(robot, c.gains, axis, 2.0);
      // Tolerance 1e-3: the response is linear to O(kStep²) ≈ 1e-6 and the central differences
      // err by O((ω h)²/6) ≲ 3e-5; a mis-scaled damping (say a forgotten lever, √(K_o) instead
      // of √(K_o + K_t ℓ²) on yaw: ζ off by a factor 2.5) is far outside it.
      EXPECT_NEAR(fitted_damping_ratio(r), chosen, 1e-3);
      if (chosen < 0.95) {
        EXPECT_NEAR(overshoot_damping_ratio(r), chosen, 1e-3);
      } else {
        EXPECT_LT(peak_overshoot(r), 1e-6 * kStep) << "critically damped: no overshoot";
      }
    }
  }
  const control::ImpedanceGains contact = interaction_gains(robot);
  EXPECT_TRUE(contact.damp_relative_to_setpoint);
  EXPECT_FALSE(free_flight_gains(robot).damp_relative_to_setpoint);
  EXPECT_DOUBLE_EQ(contact.stiffness.K_t(0, 0), GainChoice{}.normal_N_per_m);
}

// The whole free rigid body (all six degrees of freedom, Euler's equations, quaternion
// attitude), RK4 under the controller's wrench, from rest at the origin, the setpoint stepped
// along or about one axis. Returns the stepped coordinate (for a rotation, the angle about
// that body axis from the attitude's rotation vector).
Response free_body_response(const robot::MultirotorDescription& robot, const control::ImpedanceGains& gains, int axis,
                            double duration_s) {
  using Vec13 = Eigen::Matrix<double, 13, 1>;  // p_W (3), q_WB (w, x, y, z), ω_B (3), v_B (3)
  Posed X_WB_goal = Posed::Identity();
  if (axis < 3) {
    X_WB_goal.linear() = Eigen::AngleAxisd(kStep, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
  } else {
    X_WB_goal.translation() = kStep * Eigen::Vector3d::Unit(axis - 3);
  }
  const Posed X_WD = X_WB_goal * gains.X_BE;
  const Eigen::Matrix3d& J = robot.inertia_B;
  auto pose_of = [](const Vec13& x) {
    Posed X = Posed::Identity();
    X.linear() = Eigen::Quaterniond(x[3], x[4], x[5], x[6]).normalized().toRotationMatrix();
    X.translation() = x.head<3>();
    return X;
  };
  auto derivative = [&](const Vec13& x) {
    const Posed X_WB = pose_of(x);
    const Eigen::Vector3d w = x.segment<3>(7), v = x.segment<3>(10);
    Twistd V_B;
    V_B << w, v;
    const control::ImpedanceCommand c = control::impedance_wrench(X_WB, V_B, X_WD, Twistd::Zero(), gains);
    const Eigen::Vector3d tau = c.W_B.head<3>() - c.W_gravity_B.head<3>();
    const Eigen::Vector3d f = c.W_B.tail<3>() - c.W_gravity_B.tail<3>();
    const Eigen::Quaterniond q(x[3], x[4], x[5], x[6]);
    const Eigen::Quaterniond qdot = q * Eigen::Quaterniond(0, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z());
    Vec13 d;
    d.head<3>() = X_WB.linear() * v;
    d.segment<4>(3) << qdot.w(), qdot.x(), qdot.y(), qdot.z();
    d.segment<3>(7) = J.ldlt().solve(tau - w.cross(J * w));
    d.segment<3>(10) = f / robot.mass_kg - w.cross(v);
    return d;
  };
  Vec13 x = Vec13::Zero();
  x[3] = 1;
  Response r;
  const int n = static_cast<int>(duration_s / kDt);
  for (int k = 0; k <= n; ++k) {
    const Posed X = pose_of(x);
    r.t.push_back(k * kDt);
    if (axis < 3) {
      const Eigen::AngleAxisd aa(X.linear());
      r.q.push_back((aa.angle() * aa.axis())[axis]);
      r.qdot.push_back(x[7 + axis]);
    } else {
      r.q.push_back(x[axis - 3]);
      r.qdot.push_back((X.linear() * x.segment<3>(10))[axis - 3]);
    }
    const Vec13 k1 = derivative(x);
    const Vec13 k2 = derivative(x + 0.5 * kDt * k1);
    const Vec13 k3 = derivative(x + 0.5 * kDt * k2);
    const Vec13 k4 = derivative(x + kDt * k3);
    x += kDt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    x.segment<4>(3).normalize();
  }
  return r;
}

// Free, the body's axes couple through the lever (turning it moves the tip, the tip's spring
// pushes the centre of mass), so pitch, yaw, y and z are no longer single second-order modes
// and have no single damping ratio. What must hold: the axes the lever does not couple (roll
// about the boom, x along it) keep the chosen ratio exactly, and no axis overshoots more than
// a single mode with the chosen ratio would, exp(−πζ/√(1−ζ²)) (none for ζ ≥ 1). Measured
// when written: roll and x at the chosen ζ to 1e-6; the coupled axes' overshoot at most 0.366
// against 0.372 for ζ = 0.3, none with the default gains.
TEST(DefaultGains, TheFreeBodyWithItsToolIsAtLeastAsDampedAsChosen) {
  const robot::MultirotorDescription robot = robot::make_tilted_hexarotor();
  for (const Case& c : cases(robot)) {
    for (int axis = 0; axis < 6; ++axis) {
      SCOPED_TRACE(c.name + ", " + kAxis[axis]);
      const double chosen = axis < 3 ? c.zeta_rotation : c.zeta_translation;
      const Response r = free_body_response(robot, c.gains, axis, 6.0);
      if (axis == 0 || axis == 3) {
        EXPECT_NEAR(fitted_damping_ratio(r), chosen, 1e-3);  // as in the locked test
      }
      const double single_mode =
          chosen < 1 ? std::exp(-std::numbers::pi * chosen / std::sqrt(1 - chosen * chosen)) : 0.0;
      // 1e-3 of the step: a hair above a single mode's overshoot is still "as damped".
      EXPECT_LT(peak_overshoot(r) / kStep, single_mode + 1e-3);
      EXPECT_NEAR(r.q.back() / kStep, 1.0, 0.01) << "it reaches the setpoint";
      std::printf("free body, %s, %s: fit %.6f, overshoot %.4f (single mode %.4f)\n", c.name.c_str(), kAxis[axis],
                  fitted_damping_ratio(r), peak_overshoot(r) / kStep, single_mode);
    }
  }
}

TEST(DefaultGains, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const robot::MultirotorDescription robot = robot::make_tilted_hexarotor();
  const auto free_with = [&](auto change) {
    return [=] {
      GainChoice c;
      change(c);
      (void)free_flight_gains(robot, c);
    };
  };
  const auto contact_with = [&](auto change) {
    return [=] {
      GainChoice c;
      change(c);
      (void)interaction_gains(robot, c);
    };
  };
  robot::MultirotorDescription invalid = robot;
  invalid.mass_kg = -1;
  control::ImpedanceGains bad_gains = free_flight_gains(robot);
  bad_gains.mass_kg = kNaN;
  vbic::testing::expect_all_rejected({
      {"invalid robot", [&] { (void)free_flight_gains(invalid); }, "mass_kg"},
      {"translational NaN", free_with([&](auto& c) { c.translational_N_per_m = kNaN; }), "translational_N_per_m"},
      {"rotational inf", free_with([&](auto& c) { c.rotational_N_m_per_rad = kInf; }), "rotational_N_m_per_rad"},
      {"damping ratio -1", free_with([](auto& c) { c.damping_ratio = -1; }), "damping_ratio"},
      {"normal NaN", contact_with([&](auto& c) { c.normal_N_per_m = kNaN; }), "normal_N_per_m"},
      {"tangential -5", contact_with([](auto& c) { c.tangential_N_per_m = -5; }), "tangential_N_per_m"},
      {"interaction damping inf", contact_with([&](auto& c) { c.interaction_damping_ratio = kInf; }), "interaction_damping_ratio"},
      {"normal stiffness of invalid gains", [&] { (void)normal_stiffness_N_per_m(bad_gains); }, "mass_kg"},
  });
}

}  // namespace
}  // namespace vbic::autonomy
