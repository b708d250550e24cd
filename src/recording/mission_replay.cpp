#include "vbic/recording/mission_replay.hpp"

#include "vbic/autonomy/flight_controller.hpp"
#include "vbic/recording/mission_file.hpp"
#include "vbic/recording/recording.hpp"
#include "vbic/recording/recording_layout.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace vbic::recording {
namespace {

// Passes everything on to the caller's observer and keeps the phase changes to compare.
class ReplayObserver final : public autonomy::MissionObserver {
 public:
  ReplayObserver(autonomy::Plant& plant, autonomy::MissionObserver* next) : plant_(plant), next_(next) {}

  std::vector<Recording::PhaseChange> phases;

  void on_phase(autonomy::MissionPhase phase) override {
    phases.push_back({std::llround(plant_.time_s() * 1e9), autonomy::to_string(phase)});
    if (next_) next_->on_phase(phase);
  }
  void on_tick(const autonomy::ControlRecord& r, autonomy::MissionPhase phase) override {
    if (next_) next_->on_tick(r, phase);
  }
  void before_capture(int index) override {
    if (next_) next_->before_capture(index);
  }
  void on_capture(int index, const autonomy::FrameRecord& frame, const perception::CameraImages& images) override {
    if (next_) next_->on_capture(index, frame, images);
  }
  void on_tracked(int index, const perception::TrackResult& result) override {
    if (next_) next_->on_tracked(index, result);
  }
  void on_imu_calibrated(const autonomy::ImuBiases& biases) override {
    if (next_) next_->on_imu_calibrated(biases);
  }
  void on_map(const autonomy::MapProducts& map) override {
    if (next_) next_->on_map(map);
  }
  void on_dense_extended(const geometry::PointCloud& dense_W, std::size_t added) override {
    if (next_) next_->on_dense_extended(dense_W, added);
  }
  void on_plan(const autonomy::ContactPlan& plan) override {
    if (next_) next_->on_plan(plan);
  }
  void on_touch(const autonomy::ContactRecord& touch) override {
    if (next_) next_->on_touch(touch);
  }
  void on_pressed(const autonomy::ContactRecord& touch) override {
    if (next_) next_->on_pressed(touch);
  }
  void on_report(const autonomy::PhaseReport& report) override {
    if (next_) next_->on_report(report);
  }
  void on_progress(const std::string& line) override {
    if (next_) next_->on_progress(line);
  }

 private:
  autonomy::Plant& plant_;
  autonomy::MissionObserver* next_;
};

}  // namespace

std::string MissionReplay::first_difference() const {
  if (!diverged.empty()) return diverged;
  if (!commands.identical()) {
    return commands.first_difference.empty()
               ? std::to_string(commands.commands_replayed) + " commands replayed of " + std::to_string(commands.commands_recorded) + " recorded"
               : commands.first_difference;
  }
  return first_phase_difference;
}

MissionReplay replay_mission(const std::filesystem::path& dir, autonomy::MissionObserver* observer) {
  const std::filesystem::path mission_yaml = dir / "mav0" / "mission.yaml";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(mission_yaml, ec)) {
    throw std::runtime_error("replay: '" + mission_yaml.string() + "' not found; expected a mission recorded by `vbic run --record`");
  }
  const autonomy::MissionParams params = read_mission_params(mission_yaml);
  const Recording recording = read_recording(dir);
  ReplayPlant plant(recording);
  autonomy::FlightController controller(plant, robot::make_tilted_hexarotor(params.vehicle), autonomy::mission_controller_params(params),
                                        params.X_WB_start, autonomy::hover_thrusts_N(params));
  ReplayObserver replay_observer(plant, observer);
  MissionReplay out;
  try {
    autonomy::Mission mission(params, plant, controller, replay_observer);
    out.outcome = mission.run();
  } catch (const std::runtime_error& e) {
    out.diverged = std::string("the replayed mission stopped at ") + std::to_string(plant.time_s()) + " s: " + e.what();
  }
  out.commands = plant.comparison();
  out.phase_changes_recorded = static_cast<long>(recording.phases.size());
  const std::size_t n = std::max(recording.phases.size(), replay_observer.phases.size());
  for (std::size_t k = 0; k < n; ++k) {
    const bool recorded = k < recording.phases.size(), replayed = k < replay_observer.phases.size();
    if (recorded && replayed && recording.phases[k].time_ns == replay_observer.phases[k].time_ns &&
        recording.phases[k].phase == replay_observer.phases[k].phase) {
      continue;
    }
    ++out.phase_changes_differing;
    if (out.first_phase_difference.empty()) {
      const auto describe = [](const Recording::PhaseChange& c) { return "'" + c.phase + "' at " + std::to_string(1e-9 * static_cast<double>(c.time_ns)) + " s"; };
      out.first_phase_difference = "phase change " + std::to_string(k) + ": recorded " +
                                   (recorded ? describe(recording.phases[k]) : std::string("none")) + ", replayed " +
                                   (replayed ? describe(replay_observer.phases[k]) : std::string("none"));
    }
  }
  return out;
}

}  // namespace vbic::recording
