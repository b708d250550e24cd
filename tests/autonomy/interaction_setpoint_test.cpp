// The slide's setpoint: the trajectory's W-frame twist turned into D's body twist (checked
// against finite differences of the desired pose), and the plan's force offset taken from the
// gains the controller flies with (the spring then presses with f_d).
#include "vbic/autonomy/interaction_setpoint.hpp"

#include "vbic/autonomy/default_gains.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <vector>

namespace vbic::autonomy {
namespace {

using geometry::Posed;

// Footpoints on a vertical cylinder (axis z through (1.3, 0), r 0.3 m) seen from −x, on a path
// that climbs while it turns, so the normal turns in yaw and D's twist has every component.
struct CylinderPath {
  std::vector<double> theta;
  std::vector<planning::Footpoint> footpoints;
};
CylinderPath cylinder_path(int count) {
  CylinderPath out;
  for (int k = 0; k < count; ++k) {
    const double phi = -0.6 + 1.2 * k / (count - 1);
    planning::Footpoint fp;
    fp.status = planning::FootpointStatus::ok;
    fp.n_WF = Eigen::Vector3d(-std::cos(phi), std::sin(phi), 0);
    fp.p_WF = Eigen::Vector3d(1.3, 0, 1.5 + 0.1 * phi) + 0.3 * fp.n_WF;
    out.theta.push_back(phi);
    out.footpoints.push_back(fp);
  }
  return out;
}

planning::InteractionTrajectory trajectory(const CylinderPath& path, double stiffness, double f_d) {
  planning::InteractionParams params;
  params.stiffness_x_N_per_m = stiffness;
  return planning::InteractionTrajectory(path.theta, path.footpoints, planning::constant_profile(f_d),
                                         [](double theta) { return 0.3 * theta; }, params);
}

TEST(InteractionSetpoint, ItsBodyTwistIsTheDerivativeOfTheDesiredPose) {
  const CylinderPath path = cylinder_path(30);
  const planning::InteractionTrajectory traj = trajectory(path, 60.0, 5.0);
  const planning::SetpointSource source = interaction_setpoint_source(traj);
  const double h = 1e-6;
  int checked = 0;
  for (double tau = 0.05; tau < traj.duration(); tau += 0.173) {
    // The path is piecewise linear: its twist jumps at the samples, so skip the few τ where
    // a sample falls between τ and τ + h.
    const double theta_a = traj.at(tau).theta, theta_b = traj.at(tau + h).theta;
    if (std::any_of(path.theta.begin(), path.theta.end(), [&](double t) { return t >= theta_a && t <= theta_b; })) continue;
    const planning::SetpointSample s = source(tau);
    const geometry::Twistd finite = geometry::log_se3(Posed(geometry::inverse(s.X_WD) * source(tau + h).X_WD)) / h;
    EXPECT_LT((finite - s.V_D).norm(), 1e-5 * (1 + s.V_D.norm())) << "τ " << tau << "\n" << finite.transpose()
                                                                  << "\n" << s.V_D.transpose();
    EXPECT_GT(s.V_D.head<3>().norm(), 1e-3) << "the test needs a turning frame";
    EXPECT_DOUBLE_EQ(s.desired_force_N, 5.0);
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

// One source of truth for δ_off: the trajectory built with the contact gains' normal stiffness
// makes the controller's spring press with f_d when the tool sits on the footpoint.
TEST(InteractionSetpoint, ThePlansOffsetPressesWithTheDesiredForceAtTheControllersGain) {
  const robot::MultirotorDescription robot = robot::make_tilted_hexarotor();
  GainChoice choice;
  choice.normal_N_per_m = 85.0;  // not the default: the plan must follow the gains it is given
  const control::ImpedanceGains gains = interaction_gains(robot, choice);
  const double f_d = 7.0;
  const CylinderPath path = cylinder_path(20);
  const planning::InteractionTrajectory traj = trajectory(path, normal_stiffness_N_per_m(gains), f_d);
  for (const double tau : {0.0, 0.4 * traj.duration(), traj.duration()}) {
    const planning::DesiredState d = traj.at(tau);
    // The tool at the contact point, oriented as D, at rest.
    Posed X_WE = d.X_WD;
    X_WE.translation() = d.p_WF;
    const Posed X_WB = X_WE * geometry::inverse(robot.tool.X_BE);
    const control::ImpedanceCommand c =
        control::impedance_wrench(X_WB, geometry::Twistd::Zero(), d.X_WD, geometry::Twistd::Zero(), gains);
    const Eigen::Vector3d f_W = X_WB.linear() * c.W_spring_B.tail<3>();  // the spring's pull on the tool
    EXPECT_NEAR(f_W.dot(-d.n_W), f_d, 1e-9 * f_d) << "τ " << tau;  // into the surface
    EXPECT_LT((f_W + f_d * d.n_W).norm(), 1e-9 * f_d) << "no tangential force";
  }
}

TEST(InteractionSetpoint, RejectsEmptyNonFiniteAndHugeInputs) {
  const CylinderPath path = cylinder_path(6);
  const planning::InteractionTrajectory traj = trajectory(path, 60.0, 5.0);
  const planning::SetpointSource source = interaction_setpoint_source(traj);
  vbic::testing::expect_all_rejected({
      {"tau NaN", [&] { (void)source(vbic::testing::kNaN); }, "finite t"},
      {"tau inf", [&] { (void)source(vbic::testing::kInf); }, "finite t"},
  });
  // Far (finite) times clamp to the ends of the trajectory, at rest.
  const planning::SetpointSample end = source(vbic::testing::kHuge);
  EXPECT_TRUE(end.X_WD.matrix().allFinite());
  EXPECT_EQ(end.V_D, geometry::Twistd::Zero());
  EXPECT_TRUE(source(-vbic::testing::kHuge).X_WD.isApprox(traj.X_WD(0.0)));
}

}  // namespace
}  // namespace vbic::autonomy
