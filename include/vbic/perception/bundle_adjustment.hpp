#pragma once
/// \file
/// Bundle adjustment of camera poses and map points with Ceres, for motion-only (one free camera,
/// fixed points), local (a window of free keyframes) and global problems alike.
///
/// Residuals (ORB-SLAM2's): a stereo observation is (u_L, v, u_R), a mono one (u_L, v), each
/// divided by its pixel σ (the feature's pyramid scale); a Huber kernel of width √7.815 (stereo,
/// χ² 95 % with 3 dof) or √5.991 (mono, 2 dof) in σ units. Poses are parameterised as X_CW in a
/// 7-vector (Eigen quaternion, translation) on the product manifold SO(3) × R³; a camera or a
/// point flagged `fixed` is held constant (the gauge: at least one camera must be fixed, or all
/// points). The linear solver is DENSE_QR without free points, DENSE_SCHUR up to
/// `max_dense_schur_cameras` free cameras, and SPARSE_SCHUR above when a sparse library is built in.
/// W is whatever frame the problem is posed in (the map frame M when FeatureMapper calls it).
/// Ceres is used only in the .cpp; this header is Eigen only.

#include "vbic/geometry/se3.hpp"
#include "vbic/perception/stereo_calibration.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace vbic::perception {

struct BaCamera {
  geometry::Posed X_WC = geometry::Posed::Identity();
  bool fixed = false;
};

struct BaPoint {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  bool fixed = false;
};

struct BaObservation {
  int camera = 0;
  int point = 0;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  ///< left-image pixel
  double u_right = -1.0;                         ///< < 0: mono observation
  double sigma_px = 1.0;                         ///< measurement σ, pixels
  bool enabled = true;                           ///< false: left out of the solve (an outlier)

  [[nodiscard]] bool is_stereo() const { return u_right >= 0.0; }
};

struct BaProblem {
  StereoCalibration calib;
  std::vector<BaCamera> cameras;
  std::vector<BaPoint> points;
  std::vector<BaObservation> observations;
};

struct BaOptions {
  int max_iterations = 10;
  double huber_stereo = 2.7955;  ///< √7.815, in σ units
  double huber_mono = 2.4477;    ///< √5.991
  int max_dense_schur_cameras = 40;
  int num_threads = 1;
  /// Jacobians by Ceres' automatic differentiation instead of the analytic ones (same result to
  /// rounding, slower; kept to check the analytic ones).
  bool autodiff = false;

  /// Throws std::invalid_argument naming the first bad field: max_iterations < 0, a Huber width
  /// that is not finite and > 0, max_dense_schur_cameras < 0, num_threads outside [1, 256].
  void validate() const;
};

enum class BaStatus { converged, no_convergence, failed };

struct BaResult {
  BaStatus status = BaStatus::failed;
  std::string message;
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  /// Per observation, after the solve: the squared residual in σ units (χ², no kernel); +∞ when
  /// the point is behind the camera.
  std::vector<double> chi2;
};

/// χ² of one observation for a camera at X_WC and a point p_W (+∞ for a point at z_C ≤ 1e-6).
[[nodiscard]] double observation_chi2(const StereoCalibration& calib, const geometry::Posed& X_WC,
                                      const Eigen::Vector3d& p_W, const BaObservation& obs);

/// Threshold of χ² above which an observation is an outlier (7.815 stereo, 5.991 mono).
[[nodiscard]] inline double outlier_chi2(const BaObservation& obs) { return obs.is_stereo() ? 7.815 : 5.991; }

/// Optimises the free cameras and points of `problem` in place (enabled observations only) and
/// returns the outcome; `chi2` covers every observation. Throws std::invalid_argument, leaving
/// the problem as it was, for invalid options, an index out of range, a σ that is not finite and
/// > 0, a non-finite camera pose, point, pixel or u_right, the calibration's intrinsics invalid,
/// or a problem without a gauge (no fixed camera and some free point).
[[nodiscard]] BaResult solve_bundle_adjustment(BaProblem& problem, const BaOptions& options = {});

/// ORB-SLAM2's two passes: solve_bundle_adjustment with max(1, max_iterations / 2) iterations,
/// then every enabled observation whose χ² exceeds outlier_chi2() is disabled (its `enabled`
/// cleared) and the rest solved again with the remaining iterations (at least 1). Returns the
/// second pass's result (the first's if it failed). The same as two calls, bit for bit, but the
/// second pass reuses the first's Ceres problem.
[[nodiscard]] BaResult solve_bundle_adjustment_two_pass(BaProblem& problem, const BaOptions& options = {});

}  // namespace vbic::perception
