#pragma once
/// \file
/// ORB keypoints and descriptors spread over the image.
///
/// OpenCV's ORB detects FAST corners on a scale pyramid and keeps the best by Harris score, which
/// piles them up on the most contrasted texture. Mapping wants them spread out, so we ask OpenCV
/// for `oversampling` times the wanted number and keep the best few of every grid cell, round by
/// round, until `num_features` are kept (the grid bucketing of ORB-SLAM2's extractor, simplified);
/// descriptors are computed for the kept keypoints only.
/// When fewer than half the wanted number pass the FAST threshold, detection is redone with the
/// lower `fast_threshold_min` (ORB-SLAM2's fallback of 20 → 7).

#include "vbic/io/image.hpp"
#include "vbic/perception/frame.hpp"

#include <vector>

namespace vbic::perception {

/// ORB-SLAM2's proven settings (its EuRoC stereo configuration).
struct OrbParams {
  int num_features = 1200;  ///< 1 to 1'000'000
  int num_levels = 8;
  double scale_factor = 1.2;
  int fast_threshold = 20;
  int fast_threshold_min = 7;
  int cell_size_px = 32;  ///< grid cell side for bucketing, level-0 pixels
  int oversampling = 3;   ///< how many more candidates than wanted to detect before bucketing (1–100)
  int edge_threshold_px = 19;

  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

/// Scales of the pyramid levels: scale_factor^level, level 0 … num_levels − 1. Throws
/// std::invalid_argument for invalid params.
[[nodiscard]] std::vector<double> level_scales(const OrbParams& params);

/// Features of `image` (converted to grey), at most num_features; `u_right` and `depth_m` are left
/// unset (mono). Deterministic for a given image. Throws std::invalid_argument for an empty or
/// inconsistent image or invalid params.
[[nodiscard]] std::vector<Feature> extract_orb(const io::RgbImage& image, const OrbParams& params = {});

}  // namespace vbic::perception
