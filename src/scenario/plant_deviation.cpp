#include "vbic/scenario/plant_deviation.hpp"

namespace vbic::scenario {

sim::PlantTolerances plant_tolerances(const ScenarioFile::Plant& p) {
  sim::PlantTolerances t;
  t.mass = p.mass_error;
  t.inertia = p.inertia_error;
  t.com_offset_m = p.com_offset_m;
  t.rotor_tilt_deg = p.rotor_tilt_deg;
  t.rotor_position_m = p.rotor_position_m;
  t.thrust_coefficient = p.thrust_coefficient_error;
  t.drag_coefficient = p.drag_coefficient_error;
  t.motor_time_constant = p.motor_time_constant_error;
  t.idle_thrust_N = p.idle_thrust_N;
  t.max_thrust_N = p.max_thrust_N;
  t.max_thrust_rate_N_per_s = p.max_thrust_rate_N_per_s;
  return t;
}

sim::PlantDeviation draw_plant(const ScenarioFile& scenario, const robot::MultirotorDescription& robot) {
  return sim::draw_plant_deviation(plant_tolerances(scenario.plant), robot, scenario.seed);
}

}  // namespace vbic::scenario
