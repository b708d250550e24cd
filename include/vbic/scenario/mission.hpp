#pragma once
/// \file
/// The whole mission of the paper's experiment (Sec. III-B, IV-B) in the simulated world:
/// take-off, autonomous scan with online mapping, global bundle adjustment, projection of the
/// user's curve onto the map, approach to the first footpoint along its normal, slowly in the
/// last centimetres until the force sensor feels the touch, the force's rise from there, the
/// slide, retreat. Each phase reports its outcome; a phase that fails (tracking
/// lost, too few map points near the curve, a footpoint that is not ok, contact lost) stops the
/// run with its status instead of flying on. Metrics compare against the ground truth the
/// simulator has (the true mesh, the true camera poses, the true contact force).

#include "vbic/autonomy/mission_params.hpp"
#include "vbic/io/triangle_mesh.hpp"
#include "vbic/scenario/scenario_file.hpp"

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace vbic::scenario {

struct MissionOptions {
  std::filesystem::path out_dir;       ///< created if missing; every output is written atomically
  int dump_every = 0;                  ///< camera frames as PNG every N scan frames (0: none)
  /// Record the run in the ASL / EuRoC layout into this folder (FlightLoopParams::record_dir);
  /// empty: none.
  std::filesystem::path record_dir;
  std::function<void(const std::string&)> progress;  ///< one line per phase and during the scan
  /// Threads the mission's own code may use (autonomy::MissionParams::compute_threads): 0 as it
  /// comes, 1 one thread; the outputs are the same. Process-wide pools (OpenCV, llvmpipe) are
  /// capped by limit_process_threads().
  int threads = 0;
};

struct PhaseReport {
  std::string name;
  std::string status;   ///< "ok" or why not
  std::string message;
  double start_s = 0, end_s = 0;  ///< simulated time
  double wall_s = NAN;            ///< wall-clock time spent since the previous phase's report (s)
};

struct MissionMetrics {
  // mapping
  double ate_rmse_m = NAN;          ///< camera positions, estimated vs true, in W (no alignment)
  double rpe_1s_m = NAN;            ///< relative pose error over 1 s (drift), translation
  double rpe_1s_deg = NAN;          ///< and rotation
  double map_median_err_m = NAN;    ///< map points' distance to the true mesh
  double map_within_1cm = NAN;      ///< their fraction within 1 cm
  int map_points = 0;
  int dense_points = 0;             ///< the dense cloud the planner used (0: the sparse map)
  double dense_median_err_m = NAN;  ///< its points' distance to the true mesh
  int frames = 0, frames_lost = 0, keyframes = 0;
  // planning
  double footpoint_rmse_m = NAN;    ///< ok footpoints' distance to the true mesh
  double normal_mean_err_deg = NAN; ///< against the true normal at the closest point
  double ok_fraction = NAN;         ///< of the projection, before any gap was bridged
  int footpoints_from_dense = 0;    ///< rays the feature map missed and the dense cloud answered
  int footpoints_bridged = 0;       ///< filled from their neighbours (curve.bridge_gaps_m)
  // interaction
  double force_rmse_N = NAN;        ///< normal force against f_d during the slide
  double contact_fraction = NAN;    ///< share of the slide's control ticks in contact
  double path_rmse_m = NAN;         ///< tool tip to the desired footpoint, tangential part
  double tank_min_J = NAN;
  double first_touch_peak_N = NAN;  ///< peak normal force in the first second after the first touch
  double force_settle_s = NAN;      ///< first touch to the force staying within 5 % of f_d
  int contact_losses = -1;          ///< control ticks out of contact from the first touch to the slide's end
  /// Worst drift of kinetic + spring + tank + spilled − environment work over the flight
  /// (LoopSample::energy_balance_J): 0 for a passive loop, up to the integration error.
  double energy_balance_drift_J = NAN;
  // state: what the controller was given (motion capture or the visual estimate) vs the truth,
  // over every control tick of the flight
  double state_position_rmse_m = NAN;
  double state_attitude_rmse_deg = NAN;
  int camera_frames = 0;            ///< every frame the camera took (the scan's, or all flight long with `visual`)
  // timing
  double wall_s = 0, sim_s = 0;
};

struct MissionResult {
  std::string status;   ///< "ok" or the failed phase's status
  std::string message;
  std::vector<PhaseReport> phases;
  MissionMetrics metrics;
};

/// What the robot is told of the scenario (autonomy/mission_params.hpp): every key but the
/// target's mesh and pose, the simulator's noise and the seed. Reads a polyline curve's file.
/// Throws std::invalid_argument for values the mission rejects and std::runtime_error for a
/// polyline file that cannot be read.
[[nodiscard]] autonomy::MissionParams mission_params(const ScenarioFile& scenario);

/// The target's mesh as the simulator, the renderer and the evaluation use it: read
/// (io::load_mesh), scaled by target.scale. Throws std::invalid_argument naming the file when its
/// largest extent and the bounding box's largest side differ by more than 20× (a mesh in
/// millimetres read as metres), and load_mesh's errors.
[[nodiscard]] io::TriangleMesh target_mesh(const ScenarioFile::Target& target);

/// Runs the scenario and writes its outputs into options.out_dir (docs/scenario.md lists
/// them). Throws std::invalid_argument, before anything is simulated or written, for an empty
/// out_dir, dump_every < 0 or a scenario scenario::validate() rejects (as a ScenarioFile made in code
/// may be), and std::invalid_argument / std::runtime_error for a scenario that cannot be set up
/// otherwise (bad mesh, unwritable folder); a mission that fails in flight returns its status
/// instead.
[[nodiscard]] MissionResult run_mission(const ScenarioFile& scenario, const MissionOptions& options);

}  // namespace vbic::scenario
