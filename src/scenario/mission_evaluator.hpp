#pragma once
// The truth side of a mission (private): every metric that compares what the robot did with
// what the simulator knows, computed from the mission's log and products after each phase. The
// phases decide on what the robot senses; only these functions read the truth columns of the
// log (true pose, true contact force and flag, energies) and the true camera poses.

#include "mission_log.hpp"
#include "vbic/planning/interaction_trajectory.hpp"
#include "vbic/scenario/mission_evaluation.hpp"

#include <cmath>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

namespace vbic::scenario::detail {

/// The mean of value(row) over the rows of the last `window_rows` up to row `last`, not reaching
/// back before row `first` (the touch): a force/torque sensor's filtered reading.
[[nodiscard]] double window_mean(std::span<const LogRow> log, std::size_t first, std::size_t last, std::size_t window_rows,
                                 double (*value)(const LogRow&));

struct TouchAccuracy {
  double force_settle_s = NAN;      ///< from the touch to the last entry into the 5 % band (true force, filtered)
  double first_touch_peak_N = 0;    ///< peak true normal force in the first second after the touch
};
[[nodiscard]] TouchAccuracy evaluate_touch(std::span<const LogRow> log, std::size_t touch_row, double touch_s, double f_d,
                                           std::size_t window_rows);

struct SlideAccuracy {
  int ticks = 0;
  double force_rmse_N = NAN, path_rmse_m = NAN, contact_fraction = NAN, tank_min_J = INFINITY;
  std::optional<geometry::Posed> X_WB_mid_slide;  ///< the true body pose half-way along θ
};
/// Over the slide's rows, against the trajectory it followed (true normal force vs f_d(θ), the
/// tip's tangential distance to the footpoint, the true contact flag).
[[nodiscard]] SlideAccuracy evaluate_slide(std::span<const LogRow> slide_rows, const planning::InteractionTrajectory& traj);

/// Control ticks out of contact (the truth's flag) from row `from` on.
[[nodiscard]] int contact_losses(std::span<const LogRow> log, std::size_t from);

struct FlightAccuracy {
  double state_position_rmse_m = NAN, state_attitude_rmse_deg = NAN;  ///< the controller's state vs the truth
  double energy_balance_drift_J = NAN;  ///< worst drift of the energy audit from its first tick
};
[[nodiscard]] FlightAccuracy evaluate_flight(std::span<const LogRow> log);

struct CameraAccuracy {
  double ate_rmse_m = NAN;  ///< camera positions, estimated (through X_WM) vs true
  RelativePoseError rpe_1s;  ///< the estimate's drift over 1 s (relative_pose_error)
  std::vector<double> t_true, t_estimated;
  std::vector<geometry::Posed> X_WC_true, X_WC_estimated;
};
[[nodiscard]] CameraAccuracy evaluate_cameras(std::span<const CameraRecord> cameras,
                                              std::span<const perception::TrajectoryPose> estimated, const geometry::Posed& X_WM);

}  // namespace vbic::scenario::detail
