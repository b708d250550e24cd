#include "vbic/planning/interaction_trajectory.hpp"

#include "vbic/planning/curve.hpp"
#include "vbic/planning/curve_plane.hpp"
#include "vbic/planning/curve_sampling.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

namespace vbic::planning {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Footpoint ok_footpoint(const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  Footpoint fp;
  fp.status = FootpointStatus::ok;
  fp.p_WF = p;
  fp.n_WF = n;
  return fp;
}

void expect_rotation(const Eigen::Matrix3d& R) {
  ASSERT_TRUE(R.allFinite());
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
}

double angle_between(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle();
}

/// A circle of radius 0.3 m drawn at x = 0, projected along +x onto a sphere (centre (3,0,0),
/// radius 2): ground-truth footpoints and outward normals (n·x < 0, towards the robot).
struct SphereCase {
  std::vector<double> theta;
  std::vector<Footpoint> footpoints;
};
SphereCase sphere_case(int count) {
  const auto circle = make_circle(0.3);
  const CurvePlane plane = make_curve_plane(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX());
  const Eigen::Vector3d c(3.0, 0.0, 0.0);
  SphereCase out;
  for (const CurveSample& s : sample_by_count(*circle, count)) {
    const Eigen::Vector3d q = plane.to_world(s.xy);
    const double t = 3.0 - std::sqrt(4.0 - q.squaredNorm());
    const Eigen::Vector3d p = q + t * Eigen::Vector3d::UnitX();
    out.theta.push_back(s.theta);
    out.footpoints.push_back(ok_footpoint(p, (p - c).normalized()));
  }
  return out;
}

/// t at which the timing reaches arc length s (bisection; s(t) is monotone).
double time_at_arc_length(const PathTiming& timing, double s) {
  double lo = 0.0;
  double hi = timing.duration();
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (timing.arc_length_at(mid) < s ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

const ThetaProfile kForce = [](double theta) { return 5.0 + 2.0 * std::sin(theta); };
// A stiffness for the tests that do not look at δ_off (the parameter has no default).
const InteractionParams kParams{500.0, {}};

TEST(DesiredRotation, MatchesThePaperConstruction) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> roll(-3.0, 3.0);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d n = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const double phi = roll(rng);
    const auto R = desired_rotation(n, phi);
    ASSERT_TRUE(R.has_value());
    expect_rotation(*R);
    const Eigen::Vector3d x = -n;
    const Eigen::Vector3d y_D(0.0, std::cos(phi), std::sin(phi));
    EXPECT_LT((R->col(0) - x).norm(), 1e-14);
    EXPECT_LT((R->col(2) - x.cross(y_D).normalized()).norm(), 1e-12);
    // ŷ column: ŷ_D made orthogonal to x̂_D, so it lies in span(x̂_D, ŷ_D) on ŷ_D's side.
    EXPECT_LT((R->col(1) - (y_D - y_D.dot(x) * x).normalized()).norm(), 1e-12);
    EXPECT_GT(R->col(1).dot(y_D), 0.0);
  }
  // A wall facing the robot along −x with no roll gives the identity.
  EXPECT_TRUE(desired_rotation(-Eigen::Vector3d::UnitX(), 0.0)->isApprox(Eigen::Matrix3d::Identity()));
}

TEST(DesiredRotation, DegenerateAndInvalidInputs) {
  const double phi = 0.4;
  const Eigen::Vector3d y_D(0.0, std::cos(phi), std::sin(phi));
  EXPECT_FALSE(desired_rotation(y_D, phi).has_value());
  EXPECT_FALSE(desired_rotation(-y_D, phi).has_value());
  EXPECT_THROW((void)desired_rotation(Eigen::Vector3d(2, 0, 0), 0.0), std::invalid_argument);
  EXPECT_THROW((void)desired_rotation(Eigen::Vector3d::UnitX(), NAN), std::invalid_argument);
}

TEST(InteractionTrajectory, FlatWallPoseIsOffsetIntoTheSurface) {
  std::vector<Footpoint> fps;
  for (int k = 0; k < 5; ++k) {
    fps.push_back(ok_footpoint({1.0, 0.1 * k, 0.5}, -Eigen::Vector3d::UnitX()));
  }
  const InteractionParams params{400.0, {0.05, 0.1}};
  const InteractionTrajectory traj({0, 1, 2, 3, 4}, fps, constant_profile(8.0),
                                   constant_profile(0.0), params);
  EXPECT_NEAR(traj.duration(), 0.4 / 0.05 + 0.05 / 0.1, 1e-12);
  for (int i = 0; i <= 50; ++i) {
    const DesiredState s = traj.at(traj.duration() * i / 50);
    EXPECT_NEAR(s.delta_off, 8.0 / 400.0, 1e-15);  // (8)
    EXPECT_TRUE(s.X_WD.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-14));
    EXPECT_NEAR(s.X_WD.translation().x(), 1.0 + 0.02, 1e-14);  // (7): into the wall
    EXPECT_NEAR(s.X_WD.translation().y(), s.arc_length, 1e-14);
  }
  const DesiredState end = traj.at(1e9);
  EXPECT_EQ(end.t, traj.duration());
  EXPECT_NEAR(end.p_WF.y(), 0.4, 1e-14);
  EXPECT_EQ(end.theta, 4.0);
  EXPECT_LT(end.V_WD_W.norm(), 1e-15);
  EXPECT_LT(traj.at(0.0).V_WD_W.norm(), 1e-15);
}

TEST(InteractionTrajectory, SamplesSatisfyEquations7And8) {
  const SphereCase c = sphere_case(40);
  const InteractionParams params{250.0, {}};
  const InteractionTrajectory traj(c.theta, c.footpoints, kForce, constant_profile(0.1), params);
  EXPECT_TRUE(traj.degenerate_samples().empty());
  const auto& s_table = traj.timing().arc_length_table();
  for (std::size_t k = 0; k < c.theta.size(); k += 3) {
    const DesiredState s = traj.at(time_at_arc_length(traj.timing(), s_table[k]));
    const Footpoint& fp = c.footpoints[k];
    EXPECT_LT((s.p_WF - fp.p_WF).norm(), 1e-9) << k;
    EXPECT_LT((s.n_W - fp.n_WF).norm(), 1e-7) << k;
    EXPECT_NEAR(s.f_d, kForce(c.theta[k]), 1e-7);
    EXPECT_NEAR(s.delta_off, s.f_d / 250.0, 1e-15);
    const Eigen::Matrix3d R = *desired_rotation(fp.n_WF, 0.1);
    EXPECT_LT(angle_between(s.X_WD.linear(), R), 1e-7) << k;
    EXPECT_LT(angle_between(traj.sample_R_WD(k), R), 1e-12) << k;
    EXPECT_LT((s.X_WD.translation() - (fp.p_WF - s.delta_off * fp.n_WF)).norm(), 1e-8);
  }
}

TEST(InteractionTrajectory, EveryInstantIsConsistent) {
  const SphereCase c = sphere_case(25);
  const InteractionTrajectory traj(c.theta, c.footpoints, kForce,
                                   [](double theta) { return 0.2 * std::cos(theta); }, kParams);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> time(0.0, traj.duration());
  for (int i = 0; i < 300; ++i) {
    const DesiredState s = traj.at(time(rng));
    const Eigen::Matrix3d R = s.X_WD.linear();
    expect_rotation(R);
    EXPECT_LT((R.col(0) + s.n_W).norm(), 1e-14);  // x̂_D = −n̂_p
    EXPECT_NEAR(s.n_W.norm(), 1.0, 1e-14);
    EXPECT_LT((s.X_WD.translation() - (s.p_WF - s.delta_off * s.n_W)).norm(), 1e-15);
    EXPECT_NEAR(s.delta_off, s.f_d / 500.0, 1e-15);
    // Wrench (m; f): f_d along x̂_D, in D and in W, no moment.
    Vector6d F_D = Vector6d::Zero();
    F_D(3) = s.f_d;
    EXPECT_EQ(s.F_D, F_D);
    EXPECT_LT(s.F_D_W.head<3>().norm(), 1e-15);
    EXPECT_LT((s.F_D_W.tail<3>() - R * F_D.tail<3>()).norm(), 1e-13);
    EXPECT_LT((s.F_D_W.tail<3>() + s.f_d * s.n_W).norm(), 1e-13);  // pressing into the surface
  }
}

TEST(InteractionTrajectory, TwistMatchesFiniteDifferences) {
  const SphereCase c = sphere_case(30);
  const InteractionTrajectory traj(c.theta, c.footpoints, kForce, constant_profile(0.0), kParams);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> time(0.0, traj.duration());
  const double h = 1e-5;
  int checked = 0;
  while (checked < 100) {
    const double t = time(rng);
    if (t - h < 0.0 || t + h > traj.duration()) continue;
    const auto& timing = traj.timing();
    if (std::floor(timing.fractional_index_at(t - h)) !=
        std::floor(timing.fractional_index_at(t + h))) {
      continue;  // the piecewise-linear path has a kink at samples
    }
    const Eigen::Isometry3d A = traj.X_WD(t - h);
    const Eigen::Isometry3d B = traj.X_WD(t + h);
    const Eigen::AngleAxisd dR(B.linear() * A.linear().transpose());
    const Eigen::Vector3d w = dR.angle() * dR.axis() / (2 * h);
    const Eigen::Vector3d v = (B.translation() - A.translation()) / (2 * h);
    const DesiredState s = traj.at(t);
    EXPECT_LT((s.V_WD_W.head<3>() - w).norm(), 1e-6 * (1.0 + w.norm())) << t;
    EXPECT_LT((s.V_WD_W.tail<3>() - v).norm(), 1e-6 * (1.0 + v.norm())) << t;
    EXPECT_LE(s.V_WD_W.tail<3>().norm(), 0.06);  // ≈ the 0.05 m/s cruise speed
    ++checked;
  }
}

// Given rotations: the sample frames of the roll-based trajectory reproduce it.
TEST(InteractionTrajectory, GivenNominalRotationsReproduceTheRollTrajectory) {
  const SphereCase c = sphere_case(30);
  InteractionParams params = kParams;
  params.stiffness_tangential_N_per_m = 400.0;
  const InteractionTrajectory nominal(c.theta, c.footpoints, kForce, constant_profile(0.0), params);
  std::vector<Eigen::Matrix3d> R;
  for (std::size_t k = 0; k < nominal.size(); ++k) R.push_back(nominal.sample_R_WD(k));
  const InteractionTrajectory given(c.theta, c.footpoints, kForce, R, params);
  for (double t = 0; t <= nominal.duration(); t += nominal.duration() / 97) {
    const DesiredState a = nominal.at(t), b = given.at(t);
    EXPECT_LT((a.X_WD.matrix() - b.X_WD.matrix()).norm(), 1e-9) << t;
    EXPECT_LT((a.V_WD_W - b.V_WD_W).norm(), 1e-9) << t;
  }
}

// A tool tilted 10° off the normal: with the tip held on the surface, the spring
// K = diag(K_x, K_t, K_t) in D still pushes exactly f_d along −n̂ (no tangential push that
// would drag the tip off the path), and the twist is the pose's derivative.
TEST(InteractionTrajectory, TiltedToolPressesAlongTheNormal) {
  const SphereCase c = sphere_case(30);
  InteractionParams params = kParams;
  params.stiffness_x_N_per_m = 60.0;
  params.stiffness_tangential_N_per_m = 400.0;
  const InteractionTrajectory nominal(c.theta, c.footpoints, kForce, constant_profile(0.0), params);
  std::vector<Eigen::Matrix3d> R;
  for (std::size_t k = 0; k < nominal.size(); ++k) {
    R.push_back(Eigen::AngleAxisd(10 * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix() * nominal.sample_R_WD(k));
  }
  const InteractionTrajectory tilted(c.theta, c.footpoints, kForce, R, params);
  const Eigen::Matrix3d K = Eigen::Vector3d(60.0, 400.0, 400.0).asDiagonal();
  for (std::size_t k = 0; k < tilted.size(); ++k) {
    const double t = time_at_arc_length(tilted.timing(), tilted.timing().arc_length_table()[k]);
    const DesiredState d = tilted.at(t);
    const Eigen::Matrix3d& R_WD = d.X_WD.linear();
    EXPECT_NEAR(angle_between(R_WD, R[k]), 0.0, 1e-6) << k;
    const Eigen::Vector3d n = c.footpoints[k].n_WF;
    const Eigen::Vector3d spring_W = R_WD * K * R_WD.transpose() * (d.X_WD.translation() - d.p_WF);
    EXPECT_LT((spring_W + kForce(c.theta[k]) * n).norm(), 1e-6) << k;
    EXPECT_LT((d.n_W - n).norm(), 1e-6) << k;                         // the surface's normal, not −x̂_D
    EXPECT_NEAR(std::acos(-R_WD.col(0).dot(n)), 10 * kDeg, 0.5 * kDeg) << k;
  }
  const double h = 1e-5;
  for (double t = 0.37; t < tilted.duration() - 0.5; t += tilted.duration() / 23) {
    if (std::floor(tilted.timing().fractional_index_at(t - h)) != std::floor(tilted.timing().fractional_index_at(t + h))) continue;
    const Eigen::Isometry3d A = tilted.X_WD(t - h), B = tilted.X_WD(t + h);
    const Eigen::AngleAxisd dR(B.linear() * A.linear().transpose());
    const DesiredState s = tilted.at(t);
    EXPECT_LT((s.V_WD_W.head<3>() - dR.angle() * dR.axis() / (2 * h)).norm(), 1e-6) << t;
    EXPECT_LT((s.V_WD_W.tail<3>() - (B.translation() - A.translation()) / (2 * h)).norm(), 1e-6) << t;
  }
}

TEST(InteractionTrajectory, GivenRotationsRejectsBadInputs) {
  const SphereCase c = sphere_case(10);
  InteractionParams params = kParams;
  params.stiffness_tangential_N_per_m = 400.0;
  const InteractionTrajectory nominal(c.theta, c.footpoints, kForce, constant_profile(0.0), params);
  std::vector<Eigen::Matrix3d> R;
  for (std::size_t k = 0; k < nominal.size(); ++k) R.push_back(nominal.sample_R_WD(k));
  auto scaled = R, flipped = R;
  scaled[3] *= 2.0;
  flipped[4] = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R[4];
  InteractionParams no_tangential = kParams;
  vbic::testing::expect_all_rejected({
      {"one rotation short", [&] { InteractionTrajectory t(c.theta, c.footpoints, kForce, std::vector<Eigen::Matrix3d>(R.begin(), R.end() - 1), params); }, "one R_WD per footpoint"},
      {"not a rotation", [&] { InteractionTrajectory t(c.theta, c.footpoints, kForce, scaled, params); }, "R_WD[3]"},
      {"tool facing away", [&] { InteractionTrajectory t(c.theta, c.footpoints, kForce, flipped, params); }, "R_WD[4]"},
      {"no tangential stiffness", [&] { InteractionTrajectory t(c.theta, c.footpoints, kForce, R, no_tangential); }, "stiffness_tangential_N_per_m"},
  });
}

/// Normals x̂_D = (cos α, sin α, 0) with ϕ = 0: α = 90° puts n̂_p on −ŷ_D (degenerate).
std::vector<Footpoint> yawing_normals(const std::vector<double>& alpha_deg) {
  std::vector<Footpoint> fps;
  for (std::size_t k = 0; k < alpha_deg.size(); ++k) {
    const double a = alpha_deg[k] * kDeg;
    fps.push_back(ok_footpoint({0.0, 0.0, 0.01 * static_cast<double>(k)},
                               -Eigen::Vector3d(std::cos(a), std::sin(a), 0.0)));
  }
  return fps;
}

TEST(InteractionTrajectory, DegenerateRollIsFiniteAndContinuous) {
  const std::vector<double> alpha = {80, 85, 89, 89.9, 90, 89.9, 89, 85, 80};
  const auto fps = yawing_normals(alpha);
  std::vector<double> theta(alpha.size());
  for (std::size_t k = 0; k < theta.size(); ++k) theta[k] = static_cast<double>(k);
  const InteractionTrajectory traj(theta, fps, constant_profile(5.0), constant_profile(0.0), kParams);
  ASSERT_EQ(traj.degenerate_samples(), std::vector<std::size_t>{4});
  const Eigen::Matrix3d R4 = traj.sample_R_WD(4);
  expect_rotation(R4);
  EXPECT_LT((R4.col(0) + fps[4].n_WF).norm(), 1e-14);
  // The fallback keeps the neighbour's roll: rotations move only as much as the normals do.
  for (std::size_t k = 1; k < alpha.size(); ++k) {
    const double normal_step = std::abs(alpha[k] - alpha[k - 1]) * kDeg;
    EXPECT_LT(angle_between(traj.sample_R_WD(k - 1), traj.sample_R_WD(k)), normal_step + 1e-9)
        << k;
  }
  // Dense sweep of X_WD(t): no jumps in pose.
  Eigen::Isometry3d previous = traj.X_WD(0.0);
  for (int i = 1; i <= 4000; ++i) {
    const Eigen::Isometry3d X = traj.X_WD(traj.duration() * i / 4000);
    expect_rotation(X.linear());
    EXPECT_LT(angle_between(previous.linear(), X.linear()), 0.2 * kDeg) << i;
    EXPECT_LT((previous.translation() - X.translation()).norm(), 1e-3) << i;
    previous = X;
  }
  // Near (not at) the singular normal the formula itself holds and agrees with the fallback.
  const auto near = desired_rotation(yawing_normals({90.0 - 1e-3})[0].n_WF, 0.0);
  ASSERT_TRUE(near.has_value());
  EXPECT_LT(angle_between(*near, R4), 1e-4);
}

TEST(InteractionTrajectory, PassingThroughTheSingularNormalKeepsTheFormulasFlip) {
  // Documented behaviour: beyond the singular normal the formula rolls the frame by 180°.
  const InteractionTrajectory traj({0, 1, 2, 3, 4}, yawing_normals({88, 89, 90, 91, 92}),
                                   constant_profile(1.0), constant_profile(0.0), kParams);
  ASSERT_EQ(traj.degenerate_samples(), std::vector<std::size_t>{2});
  EXPECT_LT(angle_between(traj.sample_R_WD(1), traj.sample_R_WD(2)), 1.0 * kDeg + 1e-9);
  EXPECT_GT(traj.sample_R_WD(1).col(2).z(), 0.99);
  EXPECT_LT(traj.sample_R_WD(3).col(2).z(), -0.99);  // ẑ_D = −e_z once x̂_D · e_x < 0
  EXPECT_NEAR(angle_between(traj.sample_R_WD(2), traj.sample_R_WD(3)), std::numbers::pi,
              1.0 * kDeg + 1e-6);
}

TEST(InteractionTrajectory, LeadingAndAllDegenerateSamples) {
  const auto lead = yawing_normals({90, 89, 88});
  const InteractionTrajectory traj({0, 1, 2}, lead, constant_profile(1.0), constant_profile(0.0), kParams);
  ASSERT_EQ(traj.degenerate_samples(), std::vector<std::size_t>{0});
  EXPECT_LT(angle_between(traj.sample_R_WD(0), traj.sample_R_WD(1)), 1.0 * kDeg + 1e-9);
  // Every normal on ŷ_D: the fixed secondary axis ẑ_ref = e_x × ŷ_D becomes ẑ_D.
  const double phi = 0.3;
  const Eigen::Vector3d y_D(0.0, std::cos(phi), std::sin(phi));
  const std::vector<Footpoint> all = {ok_footpoint({0, 0, 0}, -y_D), ok_footpoint({0, 0, 1}, -y_D)};
  const InteractionTrajectory flat({0, 1}, all, constant_profile(1.0), constant_profile(phi), kParams);
  EXPECT_EQ(flat.degenerate_samples().size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    expect_rotation(flat.sample_R_WD(k));
    EXPECT_LT((flat.sample_R_WD(k).col(2) - Eigen::Vector3d::UnitX().cross(y_D)).norm(), 1e-14);
  }
}

TEST(InteractionTrajectory, RejectsBadInputs) {
  const SphereCase c = sphere_case(5);
  const auto build = [&](std::vector<double> theta, std::vector<Footpoint> fps, ThetaProfile f,
                         InteractionParams params = {500.0, {}}) {
    return InteractionTrajectory(std::move(theta), fps, f, constant_profile(0.0), params);
  };
  EXPECT_NO_THROW(build(c.theta, c.footpoints, kForce));
  auto bad = c.footpoints;
  bad[1].status = FootpointStatus::hole;
  try {
    build(c.theta, bad, kForce);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("footpoint 1: expected status ok, got status hole"),
              std::string::npos)
        << e.what();
  }
  bad = c.footpoints;
  bad[2].n_WF *= 1.01;
  EXPECT_THROW(build(c.theta, bad, kForce), std::invalid_argument);
  EXPECT_THROW(build(c.theta, c.footpoints, constant_profile(-1.0)), std::invalid_argument);
  EXPECT_THROW(build(c.theta, c.footpoints, constant_profile(NAN)), std::invalid_argument);
  EXPECT_THROW(build(c.theta, c.footpoints, ThetaProfile{}), std::invalid_argument);
  EXPECT_THROW(build(c.theta, c.footpoints, kForce, {0.0, {}}), std::invalid_argument);
  EXPECT_THROW(build(c.theta, c.footpoints, kForce, {500.0, {0.0, 0.1}}), std::invalid_argument);
  EXPECT_THROW(build({0, 1}, c.footpoints, kForce), std::invalid_argument);
  EXPECT_THROW(build({0}, {c.footpoints[0]}, kForce), std::invalid_argument);
  EXPECT_THROW(build({0, 2, 1, 3, 4}, c.footpoints, kForce), std::invalid_argument);
  EXPECT_THROW(InteractionTrajectory(c.theta, c.footpoints, kForce, constant_profile(INFINITY), {500.0, {}}),
               std::invalid_argument);
  // The stiffness has no default: a caller must say which one the controller flies with.
  EXPECT_THROW(build(c.theta, c.footpoints, kForce, InteractionParams{}), std::invalid_argument);
  const InteractionTrajectory traj = build(c.theta, c.footpoints, kForce);
  EXPECT_THROW((void)traj.at(NAN), std::invalid_argument);
  EXPECT_THROW((void)traj.sample_R_WD(5), std::invalid_argument);
}

TEST(InteractionTrajectory, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const SphereCase c = sphere_case(5);
  const auto build = [&](auto change, ThetaProfile f = kForce, InteractionParams params = {500.0, {}}) {
    return [=] {
      SphereCase d = c;
      change(d);
      InteractionTrajectory t(d.theta, d.footpoints, f, constant_profile(0.0), params);
    };
  };
  const auto same = [](SphereCase&) {};
  const InteractionTrajectory traj(c.theta, c.footpoints, kForce, constant_profile(0.0), {500.0, {}});
  vbic::testing::expect_all_rejected({
      {"rotation: normal NaN", [] { (void)desired_rotation({kNaN, 0, 0}, 0.0); }, "normal"},
      {"rotation: normal zero", [] { (void)desired_rotation(Eigen::Vector3d::Zero(), 0.0); }, "normal"},
      {"rotation: normal 1e300", [] { (void)desired_rotation({kHuge, 0, 0}, 0.0); }, "normal"},
      {"rotation: roll NaN", [] { (void)desired_rotation({-1, 0, 0}, kNaN); }, "roll"},
      {"rotation: roll inf", [] { (void)desired_rotation({-1, 0, 0}, kInf); }, "roll"},
      {"no footpoints", build([](auto& d) { d.theta.clear(); d.footpoints.clear(); }), ">= 2 footpoints"},
      {"theta NaN", build([&](auto& d) { d.theta[2] = kNaN; }), "theta"},
      {"theta inf", build([&](auto& d) { d.theta[4] = kInf; }), "theta"},
      {"footpoint NaN", build([&](auto& d) { d.footpoints[3].p_WF.y() = kNaN; }), "footpoint 3"},
      {"footpoint 1e300 (the chord lengths overflow)", build([&](auto& d) { d.footpoints[3].p_WF.y() = kHuge; }), "footpoint 3"},
      {"normal NaN", build([&](auto& d) { d.footpoints[1].n_WF.x() = kNaN; }), "footpoint 1"},
      {"stiffness NaN", build(same, kForce, {kNaN, {}}), "stiffness_x_N_per_m"},
      {"stiffness inf", build(same, kForce, {kInf, {}}), "stiffness_x_N_per_m"},
      {"stiffness -1", build(same, kForce, {-1.0, {}}), "stiffness_x_N_per_m"},
      {"speed NaN", build(same, kForce, {500.0, {kNaN, 0.1}}), "speed_mps"},
      {"accel inf", build(same, kForce, {500.0, {0.05, kInf}}), "max_accel_mps2"},
      {"force inf", build(same, constant_profile(kInf)), "f_d"},
      {"force 1e300 over a 1e-300 spring (the offset overflows)", build(same, constant_profile(kHuge), {1e-300, {}}), "delta_off"},
      {"at(NaN)", [&] { (void)traj.at(kNaN); }, "finite t"},
      {"at(-inf)", [&] { (void)traj.at(-kInf); }, "finite t"},
      {"sample_R_WD(SIZE_MAX)", [&] { (void)traj.sample_R_WD(static_cast<std::size_t>(-1)); }, "k <"},
  });
  EXPECT_EQ(traj.at(kHuge).t, traj.duration());  // far times clamp to the end
  EXPECT_EQ(traj.at(-kHuge).t, 0.0);
}

}  // namespace
}  // namespace vbic::planning
