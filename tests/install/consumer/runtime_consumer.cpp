// What a robot links, outside the vbic tree and against the installed package: the runtime
// (vbic::autonomy) and the recordings (vbic::recording), no simulator. It flies the flight
// controller on a plant of its own (a hovering vehicle whose motion capture wobbles), records
// it, replays the recording through a second controller and checks every command comes back
// bit for bit. Given a mission's recording (`vbic run --record DIR`), it replays the whole
// mission through the runtime (recording::replay_mission) and checks it the same way.
// run_consumer.cmake checks that the program links no ODE, OSMesa, EGL or assimp.
#include <vbic/autonomy/default_gains.hpp>
#include <vbic/autonomy/flight_controller.hpp>
#include <vbic/recording/mission_replay.hpp>
#include <vbic/recording/recording.hpp>
#include <vbic/recording/recording_plant.hpp>
#include <vbic/recording/replay_plant.hpp>

#include <Eigen/LU>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace {

class WobblingPlant final : public vbic::autonomy::Plant {
 public:
  [[nodiscard]] double time_s() const override { return static_cast<double>(step_) * 1e-3; }
  [[nodiscard]] double step_s() const override { return 1e-3; }
  vbic::robot::ImuSample imu() override { throw std::logic_error("not read"); }
  std::vector<vbic::robot::ImuSample> imu_at_rest(double) override { return {}; }
  std::optional<vbic::robot::BodyState> motion_capture() override {
    vbic::robot::BodyState s;
    s.X_WB.translation() = Eigen::Vector3d(0.01 * std::sin(0.37 * static_cast<double>(step_)), 0, 1.5);
    return s;
  }
  vbic::autonomy::WrenchSample force_torque() override { return {time_s(), vbic::geometry::Wrenchd::Zero()}; }
  vbic::perception::CameraImages capture() override { throw std::logic_error("no camera"); }
  void command(const vbic::autonomy::RotorCommand&) override {}
  void step() override { ++step_; }

 private:
  long step_ = 0;
};

}  // namespace

int replay_whole_mission(const char* dir) {
  const vbic::recording::MissionReplay replay = vbic::recording::replay_mission(dir);
  if (!replay.identical() || replay.commands.commands_recorded < 1000) {
    std::fprintf(stderr, "mission replay differs (%ld commands recorded): %s\n", replay.commands.commands_recorded,
                 replay.first_difference().c_str());
    return 1;
  }
  std::printf("runtime consumer: a whole mission (%s) replayed, %ld commands and %ld phase changes bit for bit\n",
              vbic::autonomy::to_string(replay.outcome.status), replay.commands.commands_replayed, replay.phase_changes_recorded);
  return 0;
}

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  if (argc > 1) return replay_whole_mission(argv[1]);
  const vbic::robot::MultirotorDescription robot = vbic::robot::make_tilted_hexarotor();
  vbic::control::InteractionControllerParams params;
  params.gains = vbic::autonomy::free_flight_gains(robot);
  vbic::geometry::Wrenchd W = vbic::geometry::Wrenchd::Zero();
  W[5] = robot.mass_kg * 9.81;
  const Eigen::VectorXd hover = Eigen::MatrixXd(vbic::robot::wrench_map(robot)).fullPivLu().solve(W);
  vbic::geometry::Posed X_WB = vbic::geometry::Posed::Identity();
  X_WB.translation() = Eigen::Vector3d(0, 0, 1.5);

  const fs::path dir = fs::temp_directory_path() / "vbic_runtime_consumer_recording";
  fs::remove_all(dir);
  {
    WobblingPlant plant;
    vbic::recording::RecordingWriter writer(dir, {});
    vbic::recording::RecordingPlant recorder(plant, writer, plant.step_s());
    vbic::autonomy::FlightController controller(recorder, robot, params, X_WB, hover);
    controller.run_for(0.5);
    writer.finish();
  }
  const vbic::recording::Recording recording = vbic::recording::read_recording(dir);
  vbic::recording::ReplayPlant replay(recording);
  vbic::autonomy::FlightController controller(replay, robot, params, X_WB, hover);
  controller.run_for(0.5);
  const vbic::recording::ReplayComparison c = replay.comparison();
  fs::remove_all(dir);
  if (!c.identical() || c.commands_recorded < 90) {
    std::fprintf(stderr, "replay differs: %ld of %ld commands (%s)\n", c.commands_differing, c.commands_recorded,
                 c.first_difference.c_str());
    return 1;
  }
  std::printf("runtime consumer: %ld commands replayed bit for bit\n", c.commands_replayed);
  return 0;
}
