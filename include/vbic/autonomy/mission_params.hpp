#pragma once
/// \file
/// Everything the robot is told before its mission (autonomy/mission.hpp), composed of the
/// modules' own parameter structs: the vehicle, its controller, its camera, the box the target
/// is in, the scan, the user's curve and force, the timing and the state source. No truth: the
/// target's mesh, the simulator's noise and the seed are the plant's. A scenario file is turned
/// into these by scenario::mission_params(); a recording carries them (recording/mission_file.hpp).

#include "vbic/autonomy/default_gains.hpp"
#include "vbic/autonomy/scan_path.hpp"
#include "vbic/autonomy/state_source.hpp"
#include "vbic/control/energy_tank.hpp"
#include "vbic/control/force_feedback.hpp"
#include "vbic/control/wrench_envelope.hpp"
#include "vbic/geometry/se3.hpp"
#include "vbic/perception/stereo_calibration.hpp"
#include "vbic/planning/curve_spec.hpp"
#include "vbic/planning/directed_projection.hpp"
#include "vbic/robot/multirotor.hpp"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace vbic::autonomy {

struct MissionCamera {
  perception::StereoCalibration calibration;  ///< of the rectified images (RGB-D: a virtual baseline)
  bool stereo = true;                         ///< a stereo pair, else colour + depth
  geometry::Posed X_BC = geometry::Posed::Identity();  ///< the left (or only) camera in the body frame
  double rate_hz = 10.0;                      ///< frames taken while the camera runs
};

/// The user's curve (Sec. III-A): a planar curve, projected along the plane's normal.
struct MissionCurve {
  planning::CurveSpec spec;                 ///< parsed (planning/curve_spec.hpp)
  std::vector<Eigen::Vector2d> polyline;    ///< the points of a "polyline" spec, read by the caller
  Eigen::Vector3d origin_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_W = Eigen::Vector3d::UnitX();  ///< the projection direction
  std::optional<Eigen::Vector3d> up_W;
  int samples = 100;
  planning::ProjectionMethod method = planning::ProjectionMethod::fit;
  double smoothing_m = 0.01;    ///< σ of the footpoints' smoothing along the path (0: none)
  double bridge_gaps_m = 0.0;   ///< runs of failed footpoints filled from their neighbours up to this long
  double roll_deg = 0.0;        ///< ϕ_des about the tool axis (the start of a free roll)
  bool roll_free = true;        ///< the planner may turn ϕ inside the wrench envelope
  double max_tilt_deg = 0.0;    ///< how far the tool axis may leave the normal
  /// A normal whose σ (Footpoint::normal_sigma_rad) is above this asks for a closer look, as a
  /// hole does, and the dense cloud's is taken where it is surer. Above every bundled mission's
  /// largest (2.05°, board_lean30), well below the 4° a slide can bear.
  double max_normal_sigma_deg = 2.5;
};

struct MissionTiming {
  double slide_speed_mps = 0.05;
  double max_accel_mps2 = 0.1;
  double approach_speed_mps = 0.05;  ///< from the standoff to 2 cm before the mapped surface
  double touch_speed_mps = 0.005;    ///< the last 2 cm, until the force sensor feels the touch
  double force_rise_s = 1.0;         ///< after the touch, the force's rise to f_d
};

struct MissionParams {
  robot::TiltedHexarotorParams vehicle;
  double gravity_mps2 = 9.81;
  geometry::Posed X_WB_start = geometry::Posed::Identity();  ///< hovering there when the mission starts
  double control_rate_hz = 200.0;
  GainChoice gains;
  control::EnergyTankParams tank;
  control::ForceFeedbackParams force_feedback;  ///< the controller's force loop in the slide (off: eq. (7) alone)
  /// The noise of the controller's state as the robot knows it: with the force loop on, the plan
  /// keeps a margin for the corrections it causes (control/wrench_envelope.hpp).
  control::StateNoise state_noise;
  /// σ of the tool's force sensor per axis and sample, as the robot knows it: above 0 the touch
  /// is told on the sensor's 50 ms mean (one reading would fire on noise in free air).
  double force_sensor_noise_N = 0.0;
  MissionCamera camera;
  bool dense_cloud = true;          ///< plan on the keyframes' dense cloud too (else the feature map alone)
  Eigen::Vector3d box_centre_W = Eigen::Vector3d::Zero();  ///< all the robot knows of the target
  Eigen::Vector3d box_size = Eigen::Vector3d::Ones();
  ScanParams scan;
  MissionCurve curve;
  double force_start_N = 5.0;       ///< f_d at the curve's start, linear in θ to
  double force_end_N = 5.0;         ///< f_d at its end
  MissionTiming timing;
  double friction = 0.3;            ///< the surface's friction coefficient as the robot assumes it
  double wind_gust_N = 0.0;         ///< σ of the gusts the plan keeps a margin for
  StateSource state_source = StateSource::motion_capture;
  double vision_latency_s = 0.05;   ///< a camera pose reaches the estimator this long after its frame
  /// Threads the robot's code may compute with. 0: as it comes (frames mapped in a worker thread
  /// while the flight goes on, local BA in the background, stereo features in two threads; none
  /// of those pools holds more than 2). 1: all of it in the calling thread. The outputs are the
  /// same either way (perception/mapping_session.hpp). Not part of a recording.
  int compute_threads = 0;

  /// Throws std::invalid_argument naming the first bad field: non-finite or out-of-range numbers,
  /// a calibration perception rejects, a non-rigid pose, a curve spec make_curve() rejects.
  void validate() const;
};


}  // namespace vbic::autonomy
