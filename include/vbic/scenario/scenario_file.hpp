#pragma once
/// \file
/// The mission scenario file (YAML, every key documented in docs/scenario.md): the target and
/// what the robot is told of it, the robot, gains, camera, scan, the user's curve, force and
/// timing, state source, noise and seed. Read once, here, above every module it names: each
/// choice is parsed by the module that owns it (the camera kind by perception, the renderer by
/// render, the projection method by planning, the state source by autonomy), and
/// its sections are the modules' own parameter structs where the runtime takes them as they are
/// (scan, timing, tank, force loop); scenario::mission_params() composes the rest.
/// Units are SI unless the key says otherwise.

#include "vbic/autonomy/mission_params.hpp"
#include "vbic/autonomy/scan_path.hpp"
#include "vbic/autonomy/state_source.hpp"
#include "vbic/control/energy_tank.hpp"
#include "vbic/control/force_feedback.hpp"
#include "vbic/geometry/se3.hpp"
#include "vbic/perception/camera_kind.hpp"
#include "vbic/planning/directed_projection.hpp"
#include "vbic/render/renderer_backend.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace vbic::scenario {

struct ScenarioFile {
  std::filesystem::path path;  ///< the file itself (relative paths inside resolve against it)
  std::string description;
  std::uint64_t seed = 1;
  /// The `--set` overrides load_scenario_file() applied, in order (metrics.json records them).
  std::vector<std::string> overrides;
  /// The file's YAML after the overrides, as load_scenario_file() read it, with target.mesh made
  /// absolute: `vbic run` writes it into the run folder (scenario.resolved.yaml), and that file
  /// runs the same scenario again from anywhere. Keys the file leaves out keep their defaults.
  std::string resolved_yaml;

  struct Target {
    std::filesystem::path mesh;                           ///< required
    double scale = 1.0;  ///< target.scale: metres per mesh unit (0.001 for a mesh in millimetres)
    geometry::Posed X_WT = geometry::Posed::Identity();   ///< target.pose
    Eigen::Vector3d box_centre_W = Eigen::Vector3d::Zero();  ///< required: all the robot is told
    Eigen::Vector3d box_size = Eigen::Vector3d::Zero();      ///< required, > 0
    double stiffness_N_per_m = 1.0e4;
    double damping_N_s_per_m = 50.0;
    double friction = 0.3;
  } target;

  struct Robot {
    double mass_kg = 2.5;
    double tilt_deg = 47.0;
    double tool_length_m = 0.55;
    double max_thrust_N = 12.5;
    Eigen::Vector3d start_position_W = Eigen::Vector3d(0.0, 0.0, 0.3);  ///< hovering at the start
    double start_yaw_deg = 0.0;
  } robot;

  struct Gains {
    double control_rate_hz = 200.0;
    double free_flight_N_per_m = 25.0;
    double rotational_N_m_per_rad = 25.0;
    double normal_N_per_m = 60.0;
    double tangential_N_per_m = 400.0;
    control::EnergyTankParams tank;               ///< tank_initial_J, tank_min_J, tank_max_J (control/energy_tank.hpp)
    /// The force loop (control/force_feedback.hpp): in the slide, the tool's force sensor moves
    /// the setpoint along the normal to track f_d, the tank paying; off: eq. (7) alone.
    control::ForceFeedbackParams force_feedback;  ///< force_feedback (on/off) and force_feedback_hz
  } gains;

  struct Camera {
    perception::CameraKind mode = perception::CameraKind::stereo;  ///< stereo | rgbd
    int width = 640;
    int height = 480;
    double hfov_deg = 66.0;
    double baseline_m = 0.061;
    double rate_hz = 10.0;      ///< frames fed to the mapping during the scan
    geometry::Posed X_BC;       ///< camera.mount; default 0.15 m ahead, 0.08 m up, looking along +x_B
    double image_noise_sigma = 0.0;  ///< grey levels
    render::RendererBackend renderer = render::RendererBackend::osmesa;  ///< osmesa | egl; same images
    int anisotropy = 1;         ///< max anisotropic filtering, 1–16 (render::RendererParams::max_anisotropy)
    Camera();
  } camera;

  autonomy::ScanParams scan;  ///< standoff_m, arc_deg, passes, speed_mps (autonomy/scan_path.hpp); the rest its defaults


  struct Mapping {
    bool dense = true;          ///< plan on a dense cloud from the keyframes' stereo/depth (else the sparse feature map)
  } mapping;

  struct Curve {
    std::string spec = "circle:r=0.1";  ///< as `vbic project --curve`
    Eigen::Vector3d origin_W = Eigen::Vector3d::Zero();       ///< required
    Eigen::Vector3d direction_W = Eigen::Vector3d::UnitX();   ///< projection direction
    std::optional<Eigen::Vector3d> up_W;
    int samples = 100;
    double roll_deg = 0.0;      ///< ϕ_des of R_D (Sec. II-D; the equation has no number); the start of a free roll
    /// The roll is free unless `roll_deg` is given as a number: the planner starts from ϕ = roll_deg
    /// and turns the tool about its axis only where the wrench envelope asks (autonomy/contact_attitude.hpp).
    bool roll_free = true;
    double max_tilt_deg = 0.0;  ///< how far the planner may tilt the tool axis off the normal, [0, 30] (0: never)
    planning::ProjectionMethod method = planning::ProjectionMethod::fit;  ///< fit | dp | dp_full
    double smoothing_m = 0.01;  ///< σ of the footpoints' smoothing along the path (0: none)
    double bridge_gaps_m = 0.0; ///< fill runs of failed footpoints up to this long from their neighbours (0: any failure stops)
    double max_normal_sigma_deg = 2.5;  ///< a normal less sure than this asks for a closer look (autonomy::MissionCurve)
  } curve;

  struct Force {
    double start_N = 5.0;       ///< f_d at the curve's start
    double end_N = 5.0;         ///< f_d at its end (linear in θ between)
  } force;

  autonomy::MissionTiming timing;  ///< autonomy/mission_params.hpp


  autonomy::StateSource state_source = autonomy::StateSource::motion_capture;  ///< mocap | visual (IMU + the feature mapper's camera poses)

  struct Noise {
    double mocap_position_m = 2.0e-4;
    double mocap_attitude_rad = 1.0e-3;
    double mocap_latency_s = 0.005;
    double wind_gust_N = 0.0;
    /// The tool's force/torque sensor (sim/force_sensor.hpp); all 0: ideal, the true wrench.
    double force_sensor_noise_N = 0.0;       ///< σ of the white noise per 1 kHz sample, each force axis
    double force_sensor_bias_N = 0.0;        ///< σ of the constant bias per force axis, drawn once per run
    double force_sensor_bandwidth_hz = 0.0;  ///< first-order low-pass corner (0: none)
    // state_source: visual only
    double imu_accel_bias_mps2 = 2.0e-2;  ///< σ of the accelerometer bias, drawn once per run
    double imu_gyro_bias_radps = 1.0e-3;  ///< σ of the gyro bias
    double vision_latency_s = 0.05;       ///< a camera pose reaches the estimator this long after its frame
  } noise;

  /// How the simulated vehicle differs from the model the controller keeps (sim/plant_deviation.hpp):
  /// tolerances the build is drawn within from the seed, and its rotor limits. All 0: the exact plant.
  struct Plant {
    std::string preset = "exact";          ///< exact | realistic (realistic(): the values below it starts from)
    double mass_error = 0.0;               ///< relative, mass uniform in m (1 ± this), [0, 0.5]
    double inertia_error = 0.0;            ///< relative, each principal moment on its own, [0, 0.5]
    double com_offset_m = 0.0;             ///< the centre of mass uniform in a ball of this radius around B, [0, 0.1] m
    double rotor_tilt_deg = 0.0;           ///< each thrust axis turned by up to this, [0, 10]°
    double rotor_position_m = 0.0;         ///< each hub uniform in a ball of this radius, [0, 0.1] m
    double thrust_coefficient_error = 0.0; ///< relative, per rotor, [0, 0.5]
    double drag_coefficient_error = 0.0;   ///< relative, per rotor, [0, 0.5]
    double motor_time_constant_error = 0.0;  ///< relative, per rotor, [0, 0.5]
    double idle_thrust_N = 0.0;            ///< the armed motors' lowest thrust (0: none), below the top speed's
    double max_thrust_N = 0.0;             ///< top speed as thrust (0, or above robot.max_thrust_N: the model's)
    double max_thrust_rate_N_per_s = 0.0;  ///< slew limit of each rotor's thrust (0: none), [0, 1e9]
    /// The tolerances of a real build of the paper's hexarotor (docs/scenario.md, `plant.preset`).
    [[nodiscard]] static Plant realistic();
  } plant;
};

/// Reads and checks a scenario file. Throws std::runtime_error "scenario '<path>' line N: ..."
/// naming the key for unknown keys, wrong types, out-of-range values and missing required keys.
/// `overrides` are "dotted.key=value" texts applied before the checks (value in YAML syntax,
/// e.g. "scan.passes=1", "curve.origin=[0.8, 0, 1.5]"); an error in one names "--set".
[[nodiscard]] ScenarioFile load_scenario_file(const std::filesystem::path& path,
                                              const std::vector<std::string>& overrides = {});

/// The checks load_scenario_file() makes, on a ScenarioFile made or changed in code: every value
/// finite and within the range docs/scenario.md gives, positions within ±1000 m, the choices
/// known, the start outside the box's footprint, a take-off and scan of at most an hour, and a
/// curve spec, plane and samples that make a curve within reach (a polyline file is read).
/// Throws std::invalid_argument "scenario '<path>': '<dotted.key>': ..." naming the first bad key.
void validate(const ScenarioFile& scenario);

}  // namespace vbic::scenario
