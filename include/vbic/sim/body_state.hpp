#pragma once
/// \file
/// The true rigid-body state the simulator reports: the robot's own state type, so the same
/// code reads a simulated and a real vehicle's state.
#include "vbic/robot/body_state.hpp"

namespace vbic::sim {

using BodyState = robot::BodyState;

}  // namespace vbic::sim
