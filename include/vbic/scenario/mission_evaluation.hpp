#pragma once
/// \file
/// The mission's products measured against the truth the simulator used: clouds (the feature
/// map, the dense cloud) by their points' distance to the true surface, footpoints by their
/// position and normal error. The robot's pipeline never reads the truth; these are the places
/// a run's metrics do.
#include "vbic/geometry/se3.hpp"
#include "vbic/planning/footpoint.hpp"
#include "vbic/scenario/mesh_ground_truth.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

namespace vbic::scenario {

struct CloudAccuracy {
  std::size_t points = 0;
  double median_m = NAN;    ///< median distance to the true surface (upper median for an even count)
  double within_1cm = NAN;  ///< share of points within 1 cm of it
};

/// Throws std::invalid_argument for a non-finite point (MeshGroundTruth::closest).
[[nodiscard]] CloudAccuracy evaluate_cloud(std::span<const Eigen::Vector3d> p_W, const MeshGroundTruth& truth);

struct FootpointAccuracy {
  int ok = 0;                       ///< footpoints with status ok, the only ones measured
  double rmse_m = NAN;              ///< RMS distance of their p_WF to the true surface
  double normal_mean_err_deg = NAN; ///< mean angle between n_WF and the true normal there
};

/// Throws std::invalid_argument for an ok footpoint with a non-finite position.
[[nodiscard]] FootpointAccuracy evaluate_footpoints(const std::vector<planning::Footpoint>& footpoints,
                                                    const MeshGroundTruth& truth);

struct RelativePoseError {
  int pairs = 0;
  double translation_rmse_m = NAN;  ///< RMS of the relative motion's translation error
  double rotation_rmse_deg = NAN;   ///< RMS of its rotation error
};
/// The relative pose error (the TUM RGB-D benchmark's RPE): for each pose i, the first pose j at
/// least `delta_s` later (to a microsecond: timestamps are sums of periods); the error of the estimated motion from i to j against the true one,
/// E = (X_true,i⁻¹ X_true,j)⁻¹ (X_est,i⁻¹ X_est,j). It measures drift, blind to a constant
/// offset of the whole trajectory (which the ATE counts). Throws std::invalid_argument for sizes
/// that differ, times that are not finite and non-decreasing, or delta_s not finite and > 0.
[[nodiscard]] RelativePoseError relative_pose_error(std::span<const double> t_s, std::span<const geometry::Posed> X_true,
                                                    std::span<const geometry::Posed> X_estimated, double delta_s);

}  // namespace vbic::scenario
