#pragma once
// The CLI's subcommands: each registers its options on the app and returns the action to run.
#include <CLI/CLI.hpp>

#include <cmath>
#include <functional>
#include <string>

namespace vbic::app {

/// A number check for options: CLI11's NonNegativeNumber and PositiveNumber are ranges up to
/// DBL_MAX, which their message prints in full ("not in range [0 - 1.797...e+308]").
inline CLI::Validator number_check(bool allow_zero) {
  const std::string expected = allow_zero ? "a number >= 0" : "a number > 0";
  return CLI::Validator(
      [allow_zero, expected](std::string& text) -> std::string {
        std::size_t used = 0;
        double v = 0;
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size() || !std::isfinite(v) || (allow_zero ? v < 0 : v <= 0)) {
          return "expected " + expected + ", got '" + text + "'";
        }
        return {};
      },
      allow_zero ? "NONNEGATIVE" : "POSITIVE");
}
inline const CLI::Validator kNonNegative = number_check(true);
inline const CLI::Validator kPositive = number_check(false);

/// Exit code for bad input (missing or malformed file, unknown curve, bad vector).
inline constexpr int kExitBadInput = 2;

/// Exit code for a failure the input did not cause: an I/O error writing the outputs (a full
/// disk, a folder that cannot be made), out of memory, a broken invariant, an unknown exception.
inline constexpr int kExitInternal = 3;

/// Exit code of `vbic run` when the mission stopped in a phase (status in metrics.json).
inline constexpr int kExitMissionFailed = 1;

/// `vbic project`: the planner as a tool (directed projection of a curve onto a cloud).
std::function<int()> add_project_command(CLI::App& app);

/// `vbic render`: one view of a scene file (mono, stereo or RGB-D) as a frame folder.
std::function<int()> add_render_command(CLI::App& app);

/// Exit code of `vbic replay` when the replayed commands differ from the recorded ones.
inline constexpr int kExitReplayDiffers = 1;

/// `vbic run`: the whole mission of a scenario in the simulator.
std::function<int()> add_run_command(CLI::App& app);

/// `vbic replay`: a recorded mission through the runtime alone, compared with the recording.
std::function<int()> add_replay_command(CLI::App& app);

}  // namespace vbic::app
