#pragma once
// The CLI's subcommands: each registers its options on the app and returns the action to run.
#include <CLI/CLI.hpp>

#include <functional>

namespace vbic::app {

/// Exit code for bad input (missing or malformed file, unknown curve, bad vector).
inline constexpr int kExitBadInput = 2;

/// Exit code of `vbic run` when the mission stopped in a phase (status in metrics.json).
inline constexpr int kExitMissionFailed = 1;

/// `vbic project`: the planner as a tool (directed projection of a curve onto a cloud).
std::function<int()> add_project_command(CLI::App& app);

/// `vbic render`: one view of a scene file (mono, stereo or RGB-D) as a frame folder.
std::function<int()> add_render_command(CLI::App& app);

/// `vbic run`: the whole mission of a scenario in the simulator.
std::function<int()> add_run_command(CLI::App& app);

}  // namespace vbic::app
