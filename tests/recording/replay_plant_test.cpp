// Record a flight of the simulated plant, replay it with no simulator: the same runtime gives
// the same rotor commands, bit for bit; a runtime that differs is caught at its first command.
#include "vbic/recording/replay_plant.hpp"

#include "vbic/autonomy/default_gains.hpp"
#include "vbic/autonomy/imu_rest_calibration.hpp"
#include "vbic/autonomy/setpoint_ramp.hpp"
#include "vbic/autonomy/visual_inertial_estimator.hpp"
#include "vbic/recording/recording.hpp"
#include "vbic/scenario/flight_loop.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <filesystem>
#include <optional>

namespace vbic::recording {
namespace {

namespace fs = std::filesystem;
using geometry::Posed;

struct Rig {
  robot::MultirotorDescription robot = robot::make_tilted_hexarotor();
  sim::World world{robot};
  scenario::FlightLoopParams params;
  Posed X_WB_start = Posed::Identity();
  Eigen::VectorXd hover;

  Rig() {
    X_WB_start.translation() = Eigen::Vector3d(0, 0, 1.5);
    geometry::Wrenchd W = geometry::Wrenchd::Zero();
    W[5] = robot.mass_kg * 9.81;
    hover = Eigen::MatrixXd(robot::wrench_map(robot)).fullPivLu().solve(W);
    sim::BodyState start;
    start.X_WB = X_WB_start;
    world.reset_robot(start, hover);
    params.gains = autonomy::free_flight_gains(robot);
    params.mocap.position_noise_m = 1e-3;  // noise, so that a replay of the wrong samples would show
  }
  control::InteractionControllerParams controller_params() const {
    control::InteractionControllerParams p;
    p.control_rate_hz = params.control_rate_hz;
    p.gains = params.gains;
    p.tank = params.tank;
    return p;
  }
};

// The robot's side of the flight, the same for the recorded and the replayed run: hold, a 30 cm
// ramp, stiffer gains, hold. With `imu`, the state is the visual-inertial estimate of the IMU
// alone (no camera: it drifts, which the replay must reproduce too).
void fly(autonomy::Plant& plant, autonomy::FlightController& controller, const Posed& X_WB_start, bool imu) {
  std::optional<autonomy::VisualInertialEstimator> estimator;
  if (imu) {
    autonomy::ImuRestCalibration calibration(X_WB_start.linear(), 9.81);
    for (const robot::ImuSample& s : plant.imu_at_rest(0.5)) calibration.add(s);
    robot::BodyState start;
    start.X_WB = X_WB_start;
    estimator.emplace(start, plant.time_s());
    estimator->set_imu_biases(calibration.biases().gyro_B, calibration.biases().accel_B);
    const double h = plant.step_s();
    controller.set_state_source([&, h](double) { estimator->propagate(plant.imu(), h); },
                                [&](double) { return std::optional<robot::BodyState>(estimator->estimate()); });
  }
  const Posed X_WD0 = controller.setpoint().X_WD;
  controller.run_for(0.3);
  Posed X_WD1 = X_WD0;
  X_WD1.translation().x() += 0.3;
  const autonomy::SetpointRamp ramp = autonomy::make_setpoint_ramp(X_WD0, X_WD1, 0.5);
  controller.set_setpoint(ramp.source);
  controller.run_for(ramp.duration_s);
  control::ImpedanceGains stiffer = controller.gains();
  stiffer.stiffness.K_t *= 1.5;
  EXPECT_TRUE(controller.set_gains(stiffer));
  controller.run_for(0.4);
}

class Replay : public ::testing::TestWithParam<bool> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vbic_replay_test_" + std::to_string(::getpid()) + (GetParam() ? "_imu" : "_mocap"));
    fs::remove_all(dir_);
    Rig rig;
    rig.params.record_dir = dir_;
    scenario::FlightLoop loop(rig.world, rig.params);
    fly(loop.sensors(), loop.controller(), rig.X_WB_start, GetParam());
    loop.finish_recording();
    X_WB_start_ = rig.X_WB_start;
    hover_ = rig.hover;
    params_ = rig.controller_params();
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path dir_;
  Posed X_WB_start_;
  Eigen::VectorXd hover_;
  control::InteractionControllerParams params_;
};

TEST_P(Replay, TheSameRuntimeGivesTheRecordedCommandsBitForBit) {
  const Recording recording = read_recording(dir_);
  ASSERT_GT(recording.commands.size(), 200u);
  ReplayPlant plant(recording);
  autonomy::FlightController controller(plant, robot::make_tilted_hexarotor(), params_, X_WB_start_, hover_);
  fly(plant, controller, X_WB_start_, GetParam());
  const ReplayComparison c = plant.comparison();
  EXPECT_TRUE(c.identical()) << c.first_difference;
  EXPECT_EQ(c.commands_replayed, c.commands_recorded);
  EXPECT_EQ(c.commands_differing, 0);
}

TEST_P(Replay, ARuntimeThatDiffersIsCaughtAtItsFirstCommand) {
  const Recording recording = read_recording(dir_);
  ReplayPlant plant(recording);
  control::InteractionControllerParams other = params_;
  other.gains.damping *= 1.01;
  autonomy::FlightController controller(plant, robot::make_tilted_hexarotor(), other, X_WB_start_, hover_);
  fly(plant, controller, X_WB_start_, GetParam());
  const ReplayComparison c = plant.comparison();
  EXPECT_FALSE(c.identical());
  EXPECT_GT(c.commands_differing, 0);
  EXPECT_NE(c.first_difference.find("period"), std::string::npos) << c.first_difference;
}

TEST_P(Replay, AReadTheRecordedRunDidNotMakeIsAnError) {
  const Recording recording = read_recording(dir_);
  ReplayPlant plant(recording);
  EXPECT_THROW((void)plant.capture(), std::runtime_error);  // no camera was recorded
  for (int k = 0; k < 3; ++k) plant.step();
  if (GetParam()) {
    EXPECT_THROW((void)plant.motion_capture(), std::runtime_error);  // flown on the IMU: never read
  } else {
    EXPECT_THROW((void)plant.imu(), std::runtime_error);
  }
}

INSTANTIATE_TEST_SUITE_P(StateSource, Replay, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& p) { return p.param ? "Imu" : "MotionCapture"; });

}  // namespace
}  // namespace vbic::recording
