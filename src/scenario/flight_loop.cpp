#include "vbic/scenario/flight_loop.hpp"

#include "vbic/recording/recording_plant.hpp"

#include <stdexcept>
#include <utility>

namespace vbic::scenario {
namespace {

// The controller's share of the loop's params.
control::InteractionControllerParams controller_params(const FlightLoopParams& params) {
  control::InteractionControllerParams out;
  out.control_rate_hz = params.control_rate_hz;
  out.gains = params.gains;
  out.tank = params.tank;
  out.compensate_motor_lag = params.compensate_motor_lag;
  out.force_feedback = params.force_feedback;
  return out;
}

// The plant's share.
SimulatedPlantParams plant_params(const FlightLoopParams& params) {
  params.validate();
  return {params.mocap, params.imu, params.force_sensor};
}

std::unique_ptr<recording::RecordingWriter> make_writer(const FlightLoopParams& params, double step_s) {
  if (params.record_dir.empty()) return nullptr;
  recording::RecordingSetup setup;
  setup.step_s = step_s;
  setup.camera = params.record_camera;
  return std::make_unique<recording::RecordingWriter>(params.record_dir, setup);
}

}  // namespace

void FlightLoopParams::validate() const {
  controller_params(*this).validate();  // the rate, the gains, the tank
  SimulatedPlantParams{mocap, imu, force_sensor}.validate();
}

FlightLoop::FlightLoop(sim::World& world, const FlightLoopParams& params)
    : plant_(world, plant_params(params)),
      writer_(make_writer(params, world.step_s())),
      recorder_(writer_ ? std::make_unique<recording::RecordingPlant>(plant_, *writer_, world.step_s()) : nullptr),
      front_(recorder_ ? recorder_.get() : static_cast<autonomy::Plant*>(&plant_)),
      controller_(*front_, world.robot(), controller_params(params), world.body_state().X_WB, world.rotor_thrusts_N()) {
  environment_at_start_J_ = world.environment_work_J();
}

FlightLoop::~FlightLoop() = default;

void FlightLoop::finish_recording() {
  if (writer_) writer_->finish();
}

void FlightLoop::set_state_source(std::function<void(double, const sim::BodyState&)> on_physics_step,
                                  std::function<std::optional<sim::BodyState>(double)> state) {
  if (!on_physics_step || !state) throw std::invalid_argument("FlightLoop::set_state_source: both functions are needed");
  controller_.set_state_source([this, hook = std::move(on_physics_step)](double t) { hook(t, plant_.world().body_state()); },
                               std::move(state));
}

void FlightLoop::set_setpoint(SetpointSource source, double start_s) {
  if (!source) throw std::invalid_argument("FlightLoop::set_setpoint: empty source");
  controller_.set_setpoint(std::move(source), start_s);
}

void FlightLoop::hold(const geometry::Posed& X_WD) { controller_.hold(X_WD); }

bool FlightLoop::set_gains(const control::ImpedanceGains& gains) {
  const bool accepted = controller_.set_gains(gains);
  last_.spilled_J = controller_.last().spilled_J;
  return accepted;
}

const LoopSample& FlightLoop::join_truth(const autonomy::ControlRecord& r) {
  const sim::World& world = plant_.world();
  const control::ImpedanceGains& gains = controller_.gains();
  const sim::BodyState truth = world.body_state();
  last_.time_s = r.time_s;
  last_.trajectory_time_s = r.trajectory_time_s;
  last_.X_WB = truth.X_WB;
  last_.X_WB_measured = r.X_WB_measured;
  last_.X_WE = truth.X_WB * gains.X_BE;
  last_.X_WD = r.X_WD;
  last_.X_WD_spring = r.X_WD_spring;
  last_.force_correction_N = r.force_correction_N;
  last_.W_E_contact = r.W_E_sensed;
  last_.in_contact = world.contact().in_contact;
  last_.desired_force_N = r.desired_force_N;
  last_.tank_J = r.tank_J;
  last_.spring_J = control::spring_energy(geometry::inverse(r.X_WD_spring) * last_.X_WE, gains.stiffness);
  last_.kinetic_J = world.kinetic_energy_J();
  last_.granted_fraction = r.granted_fraction;
  last_.dissipated_J = r.dissipated_J;
  last_.spilled_J = r.spilled_J;
  last_.environment_J = world.environment_work_J() - environment_at_start_J_;
  last_.allocation_scale = r.allocation_scale;
  last_.thrusts_N = r.thrusts_N;
  if (writer_) writer_->truth(r.time_s, truth, plant_.imu_model().gyro_bias(), plant_.imu_model().accel_bias());
  return last_;
}

void FlightLoop::run_for(double duration_s, const std::function<void(const LoopSample&)>& on_tick) {
  controller_.run_for(duration_s, [&](const autonomy::ControlRecord& record) {
    join_truth(record);
    if (on_tick) on_tick(last_);
  });
}

}  // namespace vbic::scenario
