#pragma once
/// \file
/// A dense point cloud of the target from the mapper's keyframes: per keyframe, points from
/// semi-global stereo matching (or from registered depth), in the keyframe's camera frame C;
/// then all keyframes fused in the map frame M at the mapper's estimated poses X_MC, on a voxel
/// grid. It fills the 3–5 cm holes between the sparse ORB map's clusters, so a curve projected
/// onto the target finds a surface everywhere the cameras saw texture.
///
/// Frames and pixels as geometry/pinhole_camera.hpp: C is the LEFT camera (x right, y down,
/// z forward), pixel centres at integers, u = fx x/z + cx. Metres.
///
/// Typical flow (after FeatureMapper::finish()):
///
///     DenseCloudBuilder builder(params);
///     for (const KeyframePose& kf : mapper.keyframes())
///       builder.add(stereo_points_C(left[kf.frame_index], right[kf.frame_index], calib, params), kf.X_MC);
///     const geometry::PointCloud cloud_M = builder.build();

#include "vbic/geometry/point_cloud.hpp"
#include "vbic/geometry/se3.hpp"
#include "vbic/io/image.hpp"
#include "vbic/perception/stereo_calibration.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace vbic::perception {

/// The disparities searched, in pixels: [min_px, min_px + count).
struct DisparityRange {
  int min_px = 0;
  int count = 0;
};

struct DenseCloudParams {
  /// Disparities searched by SGBM, a multiple of 16 starting at floor(f b / max_depth_m). 0 (the
  /// default) takes just enough to reach min_depth_m. The leftmost min + count columns of the
  /// left image get no disparity (their match would lie left of the right image).
  int num_disparities = 0;
  int block_size = 5;          ///< SGBM matching block (odd, 1–11); P1 = 8·bs², P2 = 32·bs² (OpenCV's advice)
  int uniqueness_ratio = 12;   ///< percent by which the best cost must beat the second best
  int speckle_window_px = 100; ///< disparity blobs smaller than this are removed; 0 = off
  int speckle_range_px = 1;    ///< disparity step (pixels) that separates blobs
  /// Half size of the window of the sub-pixel refinement (Gauss–Newton on the zero-mean SSD of a
  /// (2h+1)² patch, right image interpolated along its rows); 0 keeps SGBM's parabola (1/16 px
  /// steps, biased towards integers, ±4 mm at 1 m with b = 5 cm).
  int refine_half_size_px = 3;
  /// After refinement, the patches' zero-mean normalised cross-correlation must reach this:
  /// it drops matches on blank areas and at occlusions. Unused when refine_half_size_px = 0.
  double min_correlation = 0.8;
  double min_depth_m = 0.3;
  double max_depth_m = 2.5;
  int stride_px = 2;           ///< output every n-th pixel along u and v
  double voxel_m = 0.003;      ///< edge of the fusion grid's voxels
  /// A voxel is output only when points of at least this many views (add() calls) fell in it or
  /// in one of its 26 neighbours: one-view outliers (a mismatch, an occlusion edge) are dropped.
  /// The neighbours count because a view samples a surface only every stride_px pixels (4.4 mm
  /// at 1 m), sparser than the voxels. Views are told apart by their index modulo 64, so beyond
  /// 64 views the count can only be too low. 1 keeps everything, and is what one view needs.
  int min_views = 2;

  /// The range searched for this calibration (num_disparities or the default).
  /// Throws std::invalid_argument for an invalid calibration or params, or a range that would
  /// reach 2048 px (SGBM holds disparity · 16 in 16 bits; a very small min_depth_m does that).
  [[nodiscard]] DisparityRange disparity_range(const StereoCalibration& calib) const;

  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

/// Points seen by a rectified stereo pair, in the left camera frame C: SGBM (OpenCV, 3-way mode,
/// left–right check within 1 px, speckle filter), sub-pixel refinement, Z = f b / d, every
/// params.stride_px-th pixel whose Z lies in [min_depth_m, max_depth_m]. Pixels without a valid
/// disparity are left out. Throws std::invalid_argument when an image is empty or inconsistent,
/// the two differ in size or from the intrinsics, or the calibration or params are invalid.
[[nodiscard]] std::vector<Eigen::Vector3d> stereo_points_C(const io::RgbImage& left, const io::RgbImage& right,
                                                           const StereoCalibration& calib,
                                                           const DenseCloudParams& params = {});

/// Points of a metric depth image (Z along z_C, 0 or non-finite = invalid), in C, every
/// params.stride_px-th pixel with Z in [min_depth_m, max_depth_m]. Only the intrinsics of
/// `calib` are used. Throws std::invalid_argument for an empty or inconsistent image, a size
/// other than the intrinsics', depth that does not look like metres (check_depth_units), or
/// invalid intrinsics or params.
[[nodiscard]] std::vector<Eigen::Vector3d> depth_points_C(const io::DepthImage& depth,
                                                          const StereoCalibration& calib,
                                                          const DenseCloudParams& params = {});

/// Fuses the points of several views into one cloud in M: each point p_C goes to X_MC p_C and
/// into a voxel of edge voxel_m (grid aligned with M's axes at M's origin); build() gives one
/// point per voxel, the mean of its points, for voxels with enough views (min_views). The
/// output is sorted by voxel, so it depends only on the points added, not on hash order.
/// Memory: one entry per occupied voxel (about 60 bytes). Not thread-safe.
class DenseCloudBuilder {
 public:
  /// Throws std::invalid_argument for invalid params.
  explicit DenseCloudBuilder(const DenseCloudParams& params = {});

  /// Adds one view. Throws std::invalid_argument when X_MC's rotation is not a rotation or its
  /// translation is not finite, or a point is not finite or further than 2²⁰ voxels (3 km at 3 mm)
  /// from M's origin along an axis; nothing is added then.
  void add(const std::vector<Eigen::Vector3d>& points_C, const geometry::Posed& X_MC);

  /// The fused cloud in M (possibly empty).
  [[nodiscard]] geometry::PointCloud build() const;

  [[nodiscard]] int views() const { return views_; }
  [[nodiscard]] std::size_t occupied_voxels() const { return voxels_.size(); }

 private:
  struct Voxel {
    Eigen::Vector3d sum_M = Eigen::Vector3d::Zero();
    int points = 0;
    std::uint64_t view_bits = 0;  ///< bit (view index mod 64) set for each add() with a point here
  };
  DenseCloudParams params_;
  int views_ = 0;
  std::unordered_map<std::uint64_t, Voxel> voxels_;  ///< key: the 3 voxel indices, 21 bits each
};

}  // namespace vbic::perception
