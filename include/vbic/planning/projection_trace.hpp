#pragma once
/// \file
/// What the paper's directed projection did for one footpoint (Algorithm 1, eqs. (3)-(6), and
/// the selection cylinder and back-side rejection of Sec. III-A): the points of the working set
/// C_k, the iteration each one left it at and which cut removed it, and per iteration the test
/// point ξ_test, the estimate ξ_proj and the thresholds. The mechanism, for a figure (the
/// paper's Fig. 5) or a test; `DirectedProjector::project(p_WS, &trace)` fills it.
///
///     DirectedProjectionTrace trace;
///     const Footpoint fp = projector.project(p_WS, &trace);
///     for (const auto& it : trace.iterations) std::printf("%d points, xi_test %f\n", it.working_points, it.p_W_test.z());
#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace vbic::planning {

struct DirectedProjectionTrace {
  /// Which cut of iteration j removed a point from C_k.
  enum class Cut : std::uint8_t {
    kept,                 ///< still in the working set when the iteration stopped
    weight,               ///< eq. (6): α_i < α_lim
    distance,             ///< the back-side rejection only: |ξ_i − ξ_test| > distance_limit_m
    weight_and_distance,  ///< both
  };
  struct Point {
    int cloud_index = -1;  ///< index of the point in the projector's cloud
    Cut cut = Cut::kept;
    int removed_after = 0;  ///< the iteration j (1-based) whose cuts removed it; 0 when kept
  };
  /// One pass of Algorithm 1's loop (lines 7-16), in W.
  struct Iteration {
    Eigen::Vector3d p_W_test = Eigen::Vector3d::Zero();  ///< ξ_test the weights (5) are taken from
    Eigen::Vector3d p_W_proj = Eigen::Vector3d::Zero();  ///< ξ_proj of eqs. (1), (3), (4)
    int working_points = 0;                              ///< |C_k| at the start of the iteration
    double alpha_mean = 0, alpha_max = 0, alpha_lim = 0;  ///< eq. (6)
    /// The back-side rejection's distance cut (m); +infinity for dp_full, which has none.
    double distance_limit_m = 0;
    double epsilon_m = 0;  ///< the stopping threshold ε of line 11
    /// The iteration's last: it stopped on line 11 (|ξ_test − ξ_proj| ≤ ε or α_max = 1) or
    /// because the cuts would leave fewer than min_points (the set then stays as it was). No
    /// iteration is last when the loop ran out at j_max (status no_convergence).
    bool last = false;
  };

  Eigen::Vector3d p_W_start = Eigen::Vector3d::Zero();  ///< ξ_des, the curve sample
  Eigen::Vector3d direction_W = Eigen::Vector3d::UnitZ();  ///< n̂, unit
  double cylinder_radius_m = 0;  ///< ρ_cyl
  /// The selection cylinder held no point (or the method is dp_full): C_k started as the whole cloud.
  bool whole_cloud = false;
  /// C_k at j = 1: the points inside the selection cylinder (or the whole cloud), in the order
  /// the projector's spatial index holds them.
  std::vector<Point> points;
  std::vector<Iteration> iterations;
};

}  // namespace vbic::planning
