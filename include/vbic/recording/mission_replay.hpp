#pragma once
/// \file
/// A whole recorded mission replayed through the robot's runtime alone: the recording's sensor
/// streams as the plant (replay_plant.hpp), the parameters it carries (mission_file.hpp), the
/// same flight controller and mission (autonomy/mission.hpp). No simulator, renderer, physics
/// engine or GL is linked. The runtime is deterministic, so a replay of an unchanged runtime
/// gives every recorded command and phase change back bit for bit; a changed one says where it
/// first differs.
///
///     const recording::MissionReplay replay = recording::replay_mission("runs/blade.rec");
///     if (!replay.identical()) std::cerr << replay.first_difference() << '\n';

#include "vbic/autonomy/mission.hpp"
#include "vbic/autonomy/mission_observer.hpp"
#include "vbic/recording/replay_plant.hpp"

#include <filesystem>
#include <string>

namespace vbic::recording {

struct MissionReplay {
  ReplayComparison commands;           ///< every rotor command against the recorded one
  autonomy::MissionOutcome outcome;    ///< how the replayed mission ended
  long phase_changes_recorded = 0;
  long phase_changes_differing = 0;    ///< not the recorded phase at the recorded time (or missing, or extra)
  std::string first_phase_difference;
  /// The runtime asked the recording for something the recorded run never read (a sensor in a
  /// period it was not read in, say): the replay stopped there.
  std::string diverged;

  [[nodiscard]] bool identical() const {
    return diverged.empty() && commands.identical() && phase_changes_differing == 0;
  }
  /// The first difference found, in words (empty when identical).
  [[nodiscard]] std::string first_difference() const;
};

/// Replays the mission recorded in `dir` (by `vbic run --record`), telling `observer` (if any)
/// what the replayed mission does. Throws std::runtime_error when `dir` is not a mission's
/// recording (no mav0/mission.yaml) or cannot be read.
[[nodiscard]] MissionReplay replay_mission(const std::filesystem::path& dir, autonomy::MissionObserver* observer = nullptr);

}  // namespace vbic::recording
