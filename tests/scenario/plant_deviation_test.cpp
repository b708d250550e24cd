// The build a scenario's `plant:` keys draw, and the closed loop on it: the controller keeps the
// description while the world flies the deviated build.
#include "vbic/scenario/plant_deviation.hpp"

#include "vbic/autonomy/default_gains.hpp"
#include "vbic/scenario/flight_loop.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <numbers>

namespace vbic::scenario {
namespace {

ScenarioFile with_plant(const ScenarioFile::Plant& plant, std::uint64_t seed) {
  ScenarioFile sc;
  sc.plant = plant;
  sc.seed = seed;
  return sc;
}

TEST(PlantDeviationDraw, EveryKeyZeroIsTheExactPlant) {
  const auto robot = robot::make_tilted_hexarotor();
  for (std::uint64_t seed : {1u, 2u, 3u}) EXPECT_TRUE(draw_plant(with_plant({}, seed), robot).exact()) << seed;
  EXPECT_TRUE(plant_tolerances({}).exact());
}

TEST(PlantDeviationDraw, TheRealisticPresetDrawsPerSeedWithinItsTolerances) {
  const auto robot = robot::make_tilted_hexarotor();
  const ScenarioFile::Plant realistic = ScenarioFile::Plant::realistic();
  const sim::PlantTolerances t = plant_tolerances(realistic);
  EXPECT_EQ(t.mass, realistic.mass_error);
  EXPECT_EQ(t.inertia, realistic.inertia_error);
  EXPECT_EQ(t.com_offset_m, realistic.com_offset_m);
  EXPECT_EQ(t.rotor_tilt_deg, realistic.rotor_tilt_deg);
  EXPECT_EQ(t.rotor_position_m, realistic.rotor_position_m);
  EXPECT_EQ(t.thrust_coefficient, realistic.thrust_coefficient_error);
  EXPECT_EQ(t.drag_coefficient, realistic.drag_coefficient_error);
  EXPECT_EQ(t.motor_time_constant, realistic.motor_time_constant_error);
  EXPECT_EQ(t.idle_thrust_N, realistic.idle_thrust_N);
  EXPECT_EQ(t.max_thrust_N, realistic.max_thrust_N);
  EXPECT_EQ(t.max_thrust_rate_N_per_s, realistic.max_thrust_rate_N_per_s);
  const sim::PlantDeviation a = draw_plant(with_plant(realistic, 1), robot);
  const sim::PlantDeviation again = draw_plant(with_plant(realistic, 1), robot);
  const sim::PlantDeviation b = draw_plant(with_plant(realistic, 2), robot);
  EXPECT_FALSE(a.exact());
  EXPECT_EQ(a.mass_scale, again.mass_scale);
  EXPECT_EQ(a.com_offset_B, again.com_offset_B);
  EXPECT_NE(a.mass_scale, b.mass_scale);
  EXPECT_LE(std::abs(a.mass_scale - 1), realistic.mass_error);
  EXPECT_LE(a.com_offset_B.norm(), realistic.com_offset_m);
  EXPECT_NO_THROW(a.validate(robot));
}

struct Hover {
  robot::MultirotorDescription robot = robot::make_tilted_hexarotor();
  std::unique_ptr<sim::World> world;
  Eigen::Matrix<double, 6, Eigen::Dynamic> M = robot::wrench_map(robot);  // the controller's model

  explicit Hover(const sim::PlantDeviation& plant) {
    sim::WorldParams params;
    params.plant = plant;
    world = std::make_unique<sim::World>(robot, params);
    geometry::Wrenchd W = geometry::Wrenchd::Zero();
    W[5] = robot.mass_kg * params.gravity_mps2;
    sim::BodyState start;
    start.X_WB.translation() = Eigen::Vector3d(0, 0, 1.5);
    world->reset_robot(start, Eigen::MatrixXd(M).fullPivLu().solve(W));
  }
  // Holds the start for `seconds`; returns the last tick.
  LoopSample hold(double seconds) {
    FlightLoopParams params;
    params.gains = autonomy::free_flight_gains(robot);  // the description's mass: the plant's is not asked
    params.mocap.position_noise_m = 0;
    params.mocap.attitude_noise_rad = 0;
    FlightLoop loop(*world, params);
    loop.hold(world->body_state().X_WB * robot.tool.X_BE);
    loop.run_for(seconds);
    return loop.last();
  }
};

// 5 % heavier than its model: the controller (no integral term) ends up commanding the 5 % more
// thrust through its spring's sag, and the vehicle hangs below the setpoint.
TEST(PlantDeviationDraw, TheLoopCarriesTheMassErrorOnItsSpring) {
  sim::PlantDeviation heavy;
  heavy.mass_scale = 1.05;
  Hover hover(heavy);
  const double z0 = hover.world->body_state().X_WB.translation().z();
  const LoopSample s = hover.hold(15.0);
  const Eigen::Vector3d f_W = s.X_WB.linear() * (hover.M * s.thrusts_N).tail<3>();
  const double mg = hover.robot.mass_kg * 9.81;
  EXPECT_NEAR(f_W.z() / mg, 1.05, 0.002);
  EXPECT_LT(s.X_WB.translation().z(), z0 - 0.01);
  std::printf("[ measured ] +5 %% mass: thrust %.4f m g, sag %.1f mm\n", f_W.z() / mg,
              1e3 * (z0 - s.X_WB.translation().z()));
}

// The centre of mass 1 cm ahead of B: the rotors, pushing through B, must hold a torque
// c × (m g ẑ) = −m g · 1 cm about B's y axis, which the controller's spring gives only by
// pitching; the nose dips.
TEST(PlantDeviationDraw, AComOffsetGivesASteadyTorqueAndPitch) {
  sim::PlantDeviation offset;
  offset.com_offset_B = Eigen::Vector3d(0.01, 0, 0);
  Hover hover(offset);
  const LoopSample s = hover.hold(8.0);
  const Eigen::Vector3d torque_B = (hover.M * s.thrusts_N).head<3>();
  const double mg = hover.robot.mass_kg * 9.81;
  EXPECT_NEAR(torque_B.y(), -mg * 0.01, 0.02 * mg * 0.01);  // c × (m g ẑ) with ẑ ≈ z_B
  EXPECT_NEAR(torque_B.x(), 0.0, 0.02 * mg * 0.01);
  const double nose_z = s.X_WB.linear()(2, 0);  // x_B's vertical component
  EXPECT_LT(nose_z, -1e-4);
  std::printf("[ measured ] 1 cm CoM offset: torque %.4f N m (m g c = %.4f), pitch %.3f deg\n", torque_B.y(), mg * 0.01,
              std::asin(-nose_z) * 180 / std::numbers::pi);
}

}  // namespace
}  // namespace vbic::scenario
