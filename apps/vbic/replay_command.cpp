// vbic replay: a recorded mission fed back through the robot's runtime alone, its commands
// compared bit for bit with the recorded ones.
#include "commands.hpp"

#include "vbic/recording/mission_replay.hpp"

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

namespace vbic::app {
namespace {

struct ReplayOptions {
  std::string dir;
  bool quiet = false;
};

// One line per phase report, as `vbic run` prints them.
class ReplayProgress final : public autonomy::MissionObserver {
 public:
  void on_report(const autonomy::PhaseReport& r) override {
    std::printf("[%6.1f s] %s: %s%s%s\n", r.end_s, autonomy::to_string(r.phase), autonomy::to_string(r.status),
                r.message.empty() ? "" : ", ", r.message.c_str());
    std::fflush(stdout);
  }
};

int run_replay(const ReplayOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  ReplayProgress progress;
  const recording::MissionReplay replay = recording::replay_mission(o.dir, o.quiet ? nullptr : &progress);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::printf("replayed '%s' in %.1f s: mission %s (%s)\n", o.dir.c_str(), wall, autonomy::to_string(replay.outcome.status),
              replay.outcome.message.c_str());
  std::printf("  rotor commands: %ld recorded, %ld replayed, %ld differing\n", replay.commands.commands_recorded,
              replay.commands.commands_replayed, replay.commands.commands_differing);
  std::printf("  phase changes: %ld recorded, %ld differing\n", replay.phase_changes_recorded, replay.phase_changes_differing);
  if (replay.identical()) {
    std::printf("identical: the runtime reproduced every recorded command bit for bit\n");
    return 0;
  }
  std::printf("differs: %s\n", replay.first_difference().c_str());
  return kExitReplayDiffers;
}

}  // namespace

std::function<int()> add_replay_command(CLI::App& app) {
  auto options = std::make_shared<ReplayOptions>();
  CLI::App* cmd = app.add_subcommand(
      "replay", "Replay a mission recorded with `vbic run --record` through the robot's runtime alone (no simulator) and "
                "compare its commands with the recorded ones bit for bit");
  cmd->add_option("recording", options->dir, "The recording's folder (holding mav0/)")->required()->check(CLI::ExistingDirectory);
  cmd->add_flag("--quiet", options->quiet, "No progress lines");
  return [options] { return run_replay(*options); };
}

}  // namespace vbic::app
