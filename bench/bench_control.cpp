// Cost of the controller and of the simulated closed loop.
// - one control step: impedance law + allocation + motor-lag inversion, against the allocation
//   alone (its baseline);
// - one physics step (1 kHz) in free flight and with the tool pressed on a 20 k-triangle
//   target: the real-time factor is 1 ms divided by the step's time;
// - one second of the closed loop in contact (controller at 200 Hz inside the 1 kHz world).
// Run: build/bench/bench_control
#include "support/test_meshes.hpp"
#include "vbic/control/allocation.hpp"
#include "vbic/control/impedance_controller.hpp"
#include "vbic/control/motor_lag_compensator.hpp"
#include "vbic/geometry/so3.hpp"
#include "vbic/io/triangle_mesh.hpp"
#include "vbic/autonomy/default_gains.hpp"
#include "vbic/scenario/flight_loop.hpp"
#include "vbic/autonomy/setpoint_ramp.hpp"

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <memory>

namespace {

using namespace vbic;

const robot::MultirotorDescription& hexarotor() {
  static const robot::MultirotorDescription robot = robot::make_tilted_hexarotor();
  return robot;
}

Eigen::VectorXd hover_thrusts() {
  geometry::Wrenchd W = geometry::Wrenchd::Zero();
  W[5] = hexarotor().mass_kg * 9.81;
  return Eigen::MatrixXd(robot::wrench_map(hexarotor())).fullPivLu().solve(W);
}

void BM_AllocationOnly(benchmark::State& state) {
  const control::WrenchAllocator allocator(hexarotor());
  geometry::Wrenchd W_g = geometry::Wrenchd::Zero();
  W_g[5] = 24.5;
  geometry::Wrenchd W = W_g;
  W << 0.3, -0.2, 0.1, 2.0, -1.0, 24.5;
  for (auto _ : state) {
    W[0] += 1e-9;  // defeat hoisting
    benchmark::DoNotOptimize(allocator.allocate(W, W_g));
  }
}
BENCHMARK(BM_AllocationOnly);

void BM_ControlStep(benchmark::State& state) {
  const control::ImpedanceGains gains = autonomy::interaction_gains(hexarotor());
  const control::WrenchAllocator allocator(hexarotor());
  control::MotorLagCompensator motors(hexarotor().motor_time_constant_s, 0.005, 0.0, 12.5, hover_thrusts());
  geometry::Posed X_WB = geometry::Posed::Identity(), X_WD = geometry::Posed::Identity();
  X_WB.translation() = Eigen::Vector3d(0.3, 0.01, 1.5);
  X_WB.linear() = geometry::exp_so3(Eigen::Vector3d(0.01, -0.02, 0.03));
  X_WD.translation() = Eigen::Vector3d(0.93, 0.0, 1.5);
  geometry::Twistd V_B, V_D;
  V_B << 0.01, 0.02, -0.01, 0.05, 0.0, 0.01;
  V_D << 0, 0, 0, 0, 0.05, 0;
  for (auto _ : state) {
    X_WB.translation().x() += 1e-12;
    const control::ImpedanceCommand cmd = control::impedance_wrench(X_WB, V_B, X_WD, V_D, gains);
    const control::AllocationResult a = allocator.allocate(cmd.W_B, cmd.W_gravity_B);
    benchmark::DoNotOptimize(motors.command(a.thrusts_N));
  }
}
BENCHMARK(BM_ControlStep);

std::unique_ptr<sim::World> pressed_world(bool touching) {
  auto world = std::make_unique<sim::World>(hexarotor());
  // A 1 m wall of 20 k triangles at x = 1 m, facing the vehicle.
  geometry::Posed X_WT = geometry::Posed::Identity();
  X_WT.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_WT.translation() = Eigen::Vector3d(1.0, 0.0, 1.5);
  world->add_target(testing::wall_facing_plus_x(1.0, 100), X_WT);
  sim::BodyState start;
  start.X_WB.translation() = Eigen::Vector3d(touching ? 1.0 - 0.55 + 0.0005 : 0.2, 0, 1.5);
  world->reset_robot(start, hover_thrusts());
  if (touching) {  // held against the wall by a steady 5 N push
    geometry::Wrenchd push = geometry::Wrenchd::Zero();
    push[3] = 5.0;
    world->set_disturbance_W(push);
  }
  return world;
}

void BM_PhysicsStep(benchmark::State& state) {
  auto world = pressed_world(state.range(0) != 0);
  const sim::BodyState start = world->body_state();
  double contacts = 0;
  long k = 0;
  for (auto _ : state) {
    if (++k % 500 == 0) world->reset_robot(start, hover_thrusts());  // uncontrolled, it drifts off
    world->step();
    contacts += world->contact().in_contact;
  }
  state.counters["contact_fraction"] = contacts / static_cast<double>(state.iterations());
  state.counters["real_time_factor"] = benchmark::Counter(1e-3 * static_cast<double>(state.iterations()),
                                                          benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PhysicsStep)->Arg(0)->Arg(1)->ArgName("contact");

void BM_ClosedLoopSecondInContact(benchmark::State& state) {
  auto world = pressed_world(false);
  scenario::FlightLoopParams params;
  params.gains = autonomy::interaction_gains(hexarotor());
  scenario::FlightLoop loop(*world, params);
  geometry::Posed X_WD = geometry::Posed::Identity();
  X_WD.translation() = Eigen::Vector3d(1.0 + 5.0 / 60.0, 0, 1.5);
  const auto ramp = autonomy::make_setpoint_ramp(world->body_state().X_WB * hexarotor().tool.X_BE, X_WD, 0.1);
  loop.set_setpoint(ramp.source);
  loop.run_for(ramp.duration_s + 2.0);
  for (auto _ : state) loop.run_for(1.0);
  state.counters["in_contact"] = loop.last().in_contact;
  state.counters["real_time_factor"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                          benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ClosedLoopSecondInContact)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
