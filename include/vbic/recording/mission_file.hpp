#pragma once
/// \file
/// What the robot was told before a recorded mission (autonomy::MissionParams), as a recording
/// carries it: `mav0/mission.yaml`, every number with 17 significant digits (rotations as
/// matrices), so that a replay (recording/mission_replay.hpp) starts from the very same bits.

#include "vbic/autonomy/mission_params.hpp"

#include <filesystem>
#include <ostream>

namespace vbic::recording {

/// Writes `params` (validated first: std::invalid_argument names the bad field) as YAML.
void write_mission_params(std::ostream& out, const autonomy::MissionParams& params);

/// Reads a file written by write_mission_params(). Throws std::runtime_error naming the file and
/// the key that is missing or malformed, or what MissionParams::validate() rejects.
[[nodiscard]] autonomy::MissionParams read_mission_params(const std::filesystem::path& path);

}  // namespace vbic::recording
