#pragma once
/// \file
/// The mission's products measured against the truth the simulator used: clouds (the feature
/// map, the dense cloud) by their points' distance to the true surface, footpoints by their
/// position and normal error. The robot's pipeline never reads the truth; these are the places
/// a run's metrics do.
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

}  // namespace vbic::scenario
