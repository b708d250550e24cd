// The contact phases on their own, flown by the simulator against a flat wall x_W = 1 whose
// truth is known: the approach touches it where the plan says and presses f_d, the slide
// keeps the force, the retreat leaves; a plan that puts the surface too near finds nothing.
#include "vbic/autonomy/contact_phases.hpp"

#include "support/mission_params.hpp"
#include "support/test_meshes.hpp"
#include "vbic/autonomy/default_gains.hpp"
#include "vbic/autonomy/mission.hpp"
#include "vbic/scenario/flight_loop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

namespace vbic::autonomy {
namespace {

constexpr double kWallX = 1.0, kHeight = 1.5;

// Logs the true normal force of every tick beside the controller's record.
class TruthLog final : public MissionObserver {
 public:
  TruthLog(scenario::FlightLoop& loop, const sim::World& world) : loop_(loop), world_(world) {}
  void on_tick(const ControlRecord& record, MissionPhase phase) override {
    loop_.join_truth(record);
    const sim::ContactReading& c = world_.contact();
    force_N.push_back(c.in_contact ? c.f_W.dot(c.n_W) : 0.0);
    phases.push_back(phase);
  }
  void on_touch(const ContactRecord&) override { ++touches; }
  std::vector<double> force_N;
  std::vector<MissionPhase> phases;
  int touches = 0;

 private:
  scenario::FlightLoop& loop_;
  const sim::World& world_;
};

struct WallRig {
  MissionParams params = testing::valid_mission_params();
  robot::MultirotorDescription robot = robot::make_tilted_hexarotor(params.vehicle);
  std::unique_ptr<sim::World> world;
  std::unique_ptr<scenario::FlightLoop> loop;
  std::unique_ptr<TruthLog> log;
  std::unique_ptr<MissionFlight> flight;

  WallRig() {
    params.X_WB_start.translation() = Eigen::Vector3d(kWallX - 0.25 - robot.tool.X_BE.translation().x(), 0, kHeight);
    sim::WorldParams w;
    w.contact.stiffness_N_per_m = 1e4;
    w.contact.damping_N_s_per_m = 50;
    w.contact.friction_coefficient = params.friction;
    world = std::make_unique<sim::World>(robot, w);
    world->add_target(testing::grid_mesh(0.5, 0.5, 20, 20, [](double u, double v) { return Eigen::Vector3d(kWallX, u, kHeight + v); }),
                      geometry::Posed::Identity());
    sim::BodyState start;
    start.X_WB = params.X_WB_start;
    world->reset_robot(start, hover_thrusts_N(params));
    scenario::FlightLoopParams lp;
    const control::InteractionControllerParams cp = mission_controller_params(params);
    lp.control_rate_hz = cp.control_rate_hz;
    lp.gains = cp.gains;
    lp.tank = cp.tank;
    loop = std::make_unique<scenario::FlightLoop>(*world, lp);
    log = std::make_unique<TruthLog>(*loop, *world);
    flight = std::make_unique<MissionFlight>(params, loop->sensors(), loop->controller(), *log);
  }

  // A straight path across the wall at `surface_x` (where the plan believes the surface is).
  planning::InteractionTrajectory path(double surface_x) const {
    std::vector<double> theta;
    std::vector<planning::Footpoint> footpoints;
    for (int k = 0; k <= 20; ++k) {
      planning::Footpoint f;
      f.status = planning::FootpointStatus::ok;
      f.p_WF = Eigen::Vector3d(surface_x, -0.1 + 0.01 * k, kHeight);
      f.n_WF = -Eigen::Vector3d::UnitX();
      theta.push_back(k);
      footpoints.push_back(f);
    }
    planning::InteractionParams ip;
    ip.stiffness_x_N_per_m = normal_stiffness_N_per_m(flight->contact_gains());
    return {theta, footpoints, planning::constant_profile(5.0), planning::constant_profile(0.0), ip};
  }
};

TEST(ContactPhases, TouchPressSlideAndLeave) {
  WallRig rig;
  const planning::InteractionTrajectory path = rig.path(kWallX);
  const ApproachOutcome approached = approach(*rig.flight, path);
  ASSERT_FALSE(approached.failure) << approached.failure->message << " at " << rig.world->time_s() << " s, tip "
                                   << (rig.world->body_state().X_WB * rig.robot.tool.X_BE).translation().transpose() << ", "
                                   << rig.log->force_N.size() << " ticks";
  EXPECT_EQ(rig.log->touches, 1);
  EXPECT_TRUE(approached.contact.settled);
  // The tip meets the surface within the tip's radius and the state's noise of where it is.
  EXPECT_LT(std::abs(approached.contact.surface_shift_m), 5e-3);
  EXPECT_NEAR(rig.log->force_N.back(), 5.0, 0.25);  // within 5 %
  const std::size_t slide_from = rig.log->force_N.size();
  ASSERT_FALSE(slide(*rig.flight, path));
  double sq = 0;
  for (std::size_t k = slide_from; k < rig.log->force_N.size(); ++k) sq += std::pow(rig.log->force_N[k] - 5.0, 2);
  EXPECT_LT(std::sqrt(sq / static_cast<double>(rig.log->force_N.size() - slide_from)), 0.3);
  retreat(*rig.flight, path);
  EXPECT_EQ(rig.log->force_N.back(), 0.0);
  EXPECT_EQ(rig.log->phases.back(), MissionPhase::retreat);
  EXPECT_EQ(rig.flight->controller().gains().stiffness.K_t(1, 1), rig.flight->free_gains().stiffness.K_t(1, 1));
}

TEST(ContactPhases, NoTouchWhereTheMapIsFiveCentimetresShort) {
  WallRig rig;
  const ApproachOutcome approached = approach(*rig.flight, rig.path(kWallX - 0.05));  // beyond the 3 cm it looks
  ASSERT_TRUE(approached.failure);
  EXPECT_EQ(approached.failure->status, PhaseStatus::no_contact);
  EXPECT_EQ(rig.log->touches, 0);
  EXPECT_EQ(*std::max_element(rig.log->force_N.begin(), rig.log->force_N.end()), 0.0);
}

TEST(ContactPhases, TheSensorsFilterSpansFiftyMilliseconds) {
  EXPECT_EQ(force_window_ticks(200.0), 10u);
  EXPECT_EQ(force_window_ticks(10.0), 1u);
}

}  // namespace
}  // namespace vbic::autonomy
