// The robot's side of the loop against a scripted plant (no simulator): when it commands, what
// it reads, and what it refuses.
#include "vbic/autonomy/flight_controller.hpp"

#include "vbic/autonomy/default_gains.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <optional>
#include <stdexcept>

namespace vbic::autonomy {
namespace {

// A vehicle that stays where it is: motion capture delivers the start pose from period
// `first_delivery` on; the plant counts what was read and commanded.
class StillPlant final : public Plant {
 public:
  explicit StillPlant(int first_delivery) : first_delivery_(first_delivery) { X_WB_.translation() = Eigen::Vector3d(0, 0, 1.5); }
  [[nodiscard]] double time_s() const override { return static_cast<double>(step_) * 1e-3; }
  [[nodiscard]] double step_s() const override { return 1e-3; }
  robot::ImuSample imu() override { throw std::logic_error("not read in these tests"); }
  std::vector<robot::ImuSample> imu_at_rest(double) override { return {}; }
  std::optional<robot::BodyState> motion_capture() override {
    ++mocap_reads;
    if (step_ < first_delivery_) return std::nullopt;
    robot::BodyState s;
    s.X_WB = X_WB_;
    return s;
  }
  WrenchSample force_torque() override { return {time_s(), geometry::Wrenchd::Zero()}; }
  perception::CameraImages capture() override { throw std::logic_error("no camera"); }
  void command(const RotorCommand& c) override {
    command_steps.push_back(step_);
    EXPECT_EQ(c.time_s, time_s());
    last = c.thrusts_N;
  }
  void step() override { ++step_; }

  geometry::Posed X_WB_ = geometry::Posed::Identity();
  std::vector<long> command_steps;
  int mocap_reads = 0;
  Eigen::VectorXd last;

 private:
  int first_delivery_;
  long step_ = 0;
};

struct Vehicle {
  robot::MultirotorDescription robot = robot::make_tilted_hexarotor();
  control::InteractionControllerParams params;
  Eigen::VectorXd hover;
  Vehicle() {
    params.gains = free_flight_gains(robot);
    geometry::Wrenchd W = geometry::Wrenchd::Zero();
    W[5] = robot.mass_kg * 9.81;
    hover = Eigen::MatrixXd(robot::wrench_map(robot)).fullPivLu().solve(W);
  }
};

TEST(FlightController, CommandsAtItsRateOnceAStateHasArrived) {
  Vehicle s;
  StillPlant plant(/*first_delivery=*/12);
  FlightController controller(plant, s.robot, s.params, plant.X_WB_, s.hover);
  EXPECT_FALSE(controller.set_gains(interaction_gains(s.robot))) << "no state yet to judge the spring by";
  controller.run_for(0.1);
  // 200 Hz on 1 kHz periods: ticks at 0, 5, 10, ...; the first state is there at period 12.
  ASSERT_FALSE(plant.command_steps.empty());
  EXPECT_EQ(plant.command_steps.front(), 15);
  for (std::size_t k = 1; k < plant.command_steps.size(); ++k) EXPECT_EQ(plant.command_steps[k] - plant.command_steps[k - 1], 5);
  EXPECT_EQ(plant.command_steps.size(), 17u);
  // Held where it stands with hover thrusts: the command is the hover, to rounding.
  EXPECT_TRUE(plant.last.isApprox(s.hover, 1e-9)) << plant.last.transpose();
  EXPECT_TRUE(controller.set_gains(interaction_gains(s.robot)));
}

TEST(FlightController, ReadsOnlyThePlant) {
  Vehicle s;
  StillPlant plant(0);
  FlightController controller(plant, s.robot, s.params, plant.X_WB_, s.hover);
  int steps = 0;
  std::optional<robot::BodyState> estimate;
  controller.set_state_source([&](double) { ++steps; }, [&](double) { return estimate; });
  controller.run_for(0.05);
  EXPECT_EQ(steps, 50);
  EXPECT_EQ(plant.mocap_reads, 0) << "another state source replaces motion capture";
  EXPECT_TRUE(plant.command_steps.empty()) << "no estimate, no command";
}

TEST(FlightController, RejectsWhatItCannotFly) {
  Vehicle s;
  StillPlant plant(0);
  geometry::Posed sheared = geometry::Posed::Identity();
  sheared.linear()(0, 1) = 0.3;
  EXPECT_THROW(FlightController(plant, s.robot, s.params, sheared, s.hover), std::invalid_argument);
  EXPECT_THROW(FlightController(plant, s.robot, s.params, plant.X_WB_, Eigen::VectorXd::Zero(3)), std::invalid_argument);
  FlightController controller(plant, s.robot, s.params, plant.X_WB_, s.hover);
  EXPECT_THROW(controller.run_for(-1), std::invalid_argument);
  EXPECT_THROW(controller.run_for(1e12), std::invalid_argument);
  EXPECT_THROW(controller.set_setpoint({}), std::invalid_argument);
  EXPECT_THROW(controller.hold(sheared), std::invalid_argument);
  control::ImpedanceGains other = s.params.gains;
  other.mass_kg *= 2;
  EXPECT_THROW(controller.set_gains(other), std::invalid_argument);
  EXPECT_THROW(controller.set_state_source({}, [](double) { return std::optional<robot::BodyState>(); }), std::invalid_argument);
}

}  // namespace
}  // namespace vbic::autonomy
