// The simulator as the runtime's plant: its clock, its sensors' cadence, and what it refuses.
#include "vbic/scenario/simulated_plant.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <stdexcept>

namespace vbic::scenario {
namespace {

struct Rig {
  robot::MultirotorDescription robot = robot::make_tilted_hexarotor();
  sim::World world{robot};
  Eigen::VectorXd hover;
  Rig() {
    geometry::Wrenchd W = geometry::Wrenchd::Zero();
    W[5] = robot.mass_kg * 9.81;
    hover = Eigen::MatrixXd(robot::wrench_map(robot)).fullPivLu().solve(W);
    sim::BodyState start;
    start.X_WB.translation() = Eigen::Vector3d(0, 0, 1.5);
    world.reset_robot(start, hover);
  }
};

TEST(SimulatedPlant, ItsClockIsThePhysicsStepsAndTheImuAtRestPrecedesIt) {
  Rig rig;
  SimulatedPlant plant(rig.world, {});
  for (int k = 0; k < 7; ++k) plant.step();
  EXPECT_EQ(plant.time_s(), 7 * plant.step_s());
  const std::vector<robot::ImuSample> rest = plant.imu_at_rest(0.005);
  ASSERT_EQ(rest.size(), 5u);
  for (std::size_t k = 0; k < rest.size(); ++k) EXPECT_EQ(rest[k].time_s, static_cast<double>(2 + static_cast<long>(k)) * plant.step_s());
  // At rest the accelerometer reads gravity up, to its bias and noise (ImuParams: 0.02 m/s² bias).
  EXPECT_NEAR(rest.back().accel_B.z(), 9.81, 0.2);
  EXPECT_EQ(plant.imu().time_s, plant.time_s());
}

TEST(SimulatedPlant, MotionCaptureDeliversTheTruthAfterItsLatency) {
  Rig rig;
  SimulatedPlantParams params;
  params.mocap.latency_s = 0.005;
  params.mocap.position_noise_m = 0;
  params.mocap.attitude_noise_rad = 0;
  SimulatedPlant plant(rig.world, params);
  EXPECT_FALSE(plant.motion_capture().has_value()) << "nothing delivered at t = 0";
  while (!plant.motion_capture()) {
    plant.command({plant.time_s(), rig.hover});
    plant.step();
  }
  EXPECT_GE(plant.time_s() + 1e-12, 0.005);
  const robot::BodyState seen = *plant.motion_capture();
  EXPECT_LT((seen.X_WB.translation() - Eigen::Vector3d(0, 0, 1.5)).norm(), 1e-3);
  // Reads within a period are the same reading.
  EXPECT_TRUE(plant.motion_capture()->X_WB.isApprox(seen.X_WB, 0));
}

TEST(SimulatedPlant, RefusesWhatItCannotDo) {
  Rig rig;
  SimulatedPlant plant(rig.world, {});
  EXPECT_THROW((void)plant.capture(), std::logic_error);  // no camera set
  EXPECT_THROW(plant.set_camera({}), std::invalid_argument);
  EXPECT_THROW((void)plant.imu_at_rest(-1), std::invalid_argument);
  EXPECT_THROW((void)plant.imu_at_rest(1e9), std::invalid_argument);
  EXPECT_THROW(plant.command({0, Eigen::VectorXd::Zero(3)}), std::invalid_argument);
  SimulatedPlantParams bad;
  bad.imu.accel_bias_std = -1;
  EXPECT_THROW(SimulatedPlant(rig.world, bad), std::invalid_argument);
  EXPECT_EQ(plant.force_torque().W_E, geometry::Wrenchd::Zero()) << "in free air the tool feels nothing";
}

}  // namespace
}  // namespace vbic::scenario
