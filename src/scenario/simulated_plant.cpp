#include "vbic/scenario/simulated_plant.hpp"

#include "vbic/render/camera_rig.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace vbic::scenario {

void SimulatedPlantParams::validate() const {
  mocap.validate();
  imu.validate();
  force_sensor.validate();
}

namespace {
const SimulatedPlantParams& validated(const SimulatedPlantParams& params) {
  params.validate();
  return params;
}
}  // namespace

SimulatedPlant::SimulatedPlant(sim::World& world, const SimulatedPlantParams& params)
    : world_(world), mocap_(validated(params).mocap), imu_(params.imu), force_sensor_(params.force_sensor) {}

void SimulatedPlant::set_camera(const SimulatedCamera& camera) {
  if (camera.rig == nullptr) throw std::invalid_argument("SimulatedPlant::set_camera: no camera rig");
  if (!camera.X_BC.matrix().allFinite() || !geometry::is_rotation(Eigen::Matrix3d(camera.X_BC.linear()))) {
    throw std::invalid_argument("SimulatedPlant::set_camera: X_BC must be a finite rigid motion");
  }
  camera_ = camera;
}

double SimulatedPlant::time_s() const { return world_.time_s(); }
double SimulatedPlant::step_s() const { return world_.step_s(); }

robot::ImuSample SimulatedPlant::imu() { return imu_.measure(world_.time_s(), world_.body_state(), world_.step_s()); }

std::vector<robot::ImuSample> SimulatedPlant::imu_at_rest(double duration_s) {
  if (!(std::isfinite(duration_s) && duration_s >= 0 && duration_s <= 3600)) {
    throw std::invalid_argument("SimulatedPlant::imu_at_rest: duration_s must be in [0, 3600] s, got " +
                                std::to_string(duration_s));
  }
  const double h = world_.step_s();
  const sim::BodyState at_rest = world_.body_state();
  const long samples = std::lround(duration_s / h);
  // On the period grid (sample k of the periods before now), as every time this plant gives.
  const long now = std::lround(world_.time_s() / h);
  std::vector<robot::ImuSample> out;
  out.reserve(static_cast<std::size_t>(samples));
  for (long k = 0; k < samples; ++k) out.push_back(imu_.measure(static_cast<double>(now - samples + k) * h, at_rest, h));
  return out;
}

void SimulatedPlant::observe_motion_capture() {
  if (mocap_observed_period_ == periods_) return;
  mocap_.observe(world_.time_s(), world_.body_state());
  mocap_observed_period_ = periods_;
}

std::optional<robot::BodyState> SimulatedPlant::motion_capture() {
  observe_motion_capture();
  return mocap_.latest(world_.time_s());
}

void SimulatedPlant::observe_force_torque() {
  if (force_observed_period_ == periods_) return;
  force_reading_ = force_sensor_.measure(world_.contact().W_E, world_.step_s());
  force_observed_period_ = periods_;
}

autonomy::WrenchSample SimulatedPlant::force_torque() {
  observe_force_torque();
  return {world_.time_s(), force_reading_};
}

perception::CameraImages SimulatedPlant::capture() {
  if (!camera_) throw std::logic_error("SimulatedPlant::capture: no camera (set_camera)");
  last_capture_X_WC_ = world_.body_state().X_WB * camera_->X_BC;
  perception::CameraImages images;
  images.timestamp_s = world_.time_s();
  if (camera_->stereo) {
    render::StereoFrame stereo = camera_->rig->render_stereo(last_capture_X_WC_, camera_->stereo_left_depth);
    images.colour = std::move(stereo.left);
    images.right = std::move(stereo.right);
    last_left_depth_ = std::move(stereo.left_depth);
  } else {
    render::RgbdFrame rgbd = camera_->rig->render_rgbd(last_capture_X_WC_);
    images.colour = std::move(rgbd.colour);
    images.depth = std::move(rgbd.depth);
  }
  return images;
}

void SimulatedPlant::command(const autonomy::RotorCommand& command) { world_.command_thrusts(command.thrusts_N); }

void SimulatedPlant::step() {
  observe_motion_capture();
  observe_force_torque();
  world_.step();
  ++periods_;
}

}  // namespace vbic::scenario
