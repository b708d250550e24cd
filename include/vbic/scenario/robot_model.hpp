#pragma once
/// \file
/// Triangle meshes of the vehicle for third-person views (the paper's Fig. 6a): hub, arms,
/// rotor discs tilted as the description says, the tool's boom and tip, in B's frame. Drawn
/// with the project's renderer; the simulator's physics does not use them.

#include "vbic/io/triangle_mesh.hpp"
#include "vbic/robot/multirotor.hpp"

#include <vector>

namespace vbic::scenario {

/// One mesh per colour: frame and arms (dark grey), rotor discs (light grey), tool (orange).
/// Throws std::invalid_argument for an invalid description or parts beyond ±1e6 m of the body.
[[nodiscard]] std::vector<io::TriangleMesh> make_robot_model(const robot::MultirotorDescription& robot);

}  // namespace vbic::scenario
