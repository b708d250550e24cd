#pragma once
/// \file
/// The simulated build a scenario's `plant:` keys draw (docs/scenario.md): the tolerances of the
/// file as sim::PlantTolerances, and the deviation drawn from the scenario's seed for the
/// vehicle the robot is told of. The world flies the deviated build; the robot keeps the
/// description (sim/plant_deviation.hpp).
#include "vbic/robot/multirotor.hpp"
#include "vbic/scenario/scenario_file.hpp"
#include "vbic/sim/plant_deviation.hpp"

namespace vbic::scenario {

/// The file's `plant:` keys as the simulator's tolerances (the same numbers; preset expanded).
[[nodiscard]] sim::PlantTolerances plant_tolerances(const ScenarioFile::Plant& plant);

/// The build of this run: drawn from scenario.seed within the scenario's tolerances, for the
/// vehicle `robot` (the description the mission makes of the scenario). Every `plant:` key 0
/// gives the exact plant (PlantDeviation::exact()). Throws std::invalid_argument for values
/// sim::PlantTolerances::validate rejects.
[[nodiscard]] sim::PlantDeviation draw_plant(const ScenarioFile& scenario, const robot::MultirotorDescription& robot);

}  // namespace vbic::scenario
