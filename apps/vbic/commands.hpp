#pragma once
// The CLI's subcommands: each registers its options on the app and returns the action to run.
#include <CLI/CLI.hpp>

#include <functional>

namespace vbic::app {

/// Exit code for bad input (missing or malformed file, unknown curve, bad vector).
inline constexpr int kExitBadInput = 2;

/// `vbic project`: the planner as a tool (directed projection of a curve onto a cloud).
std::function<int()> add_project_command(CLI::App& app);

}  // namespace vbic::app
