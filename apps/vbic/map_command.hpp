#pragma once
// `vbic map`: declared here rather than in commands.hpp so that it can be added without touching
// the other subcommands' header (main.cpp includes both).
#include <CLI/CLI.hpp>

#include <functional>

namespace vbic::app {

/// Exit code of `vbic map` when the images were read but mapping failed (never initialised,
/// every frame lost, the final bundle adjustment failed).
inline constexpr int kExitMappingFailed = 1;

/// `vbic map`: feature mapping of an image sequence on disk (TUM RGB-D, EuRoC, vbic frames).
std::function<int()> add_map_command(CLI::App& app);

}  // namespace vbic::app
