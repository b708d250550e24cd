#pragma once
/// \file
/// The stereo and RGB-D front ends: one Frame (features with their right-image coordinate) from a
/// rectified stereo pair, or from a colour image with its registered depth.
///
/// Stereo (ORB-SLAM2's ComputeStereoMatches): each left feature is matched to the right features
/// of the same rows (± 2 pyramid-scale pixels), within the disparity range of [min, max] depth and
/// ±1 pyramid level, by Hamming distance; the match is refined to sub-pixel by the sum of absolute
/// differences of an 11 × 11 patch over ±5 px and a parabola through the best three; matches whose
/// patch difference is far above the median are dropped.
/// RGB-D: the depth at the feature's pixel gives u_R = u − fx b / Z with the virtual baseline b.

#include "vbic/io/image.hpp"
#include "vbic/perception/frame.hpp"
#include "vbic/perception/orb_features.hpp"
#include "vbic/perception/stereo_calibration.hpp"

namespace vbic::perception {

struct FrontEndParams {
  OrbParams orb;
  double min_depth_m = 0.1;
  /// Beyond this depth a feature is kept as mono: its stereo depth is too uncertain. 0 means
  /// ORB-SLAM2's 40 baselines.
  double max_depth_m = 0.0;
  int max_descriptor_distance = 75;  ///< Hamming, of 256 bits, for a left–right match
  int patch_half_size_px = 5;  ///< 1–64
  int sad_search_px = 5;       ///< 1–64
  /// Stereo: extract the left and right features in two threads (same result as one thread).
  bool parallel_stereo_extraction = true;

  [[nodiscard]] double max_depth(const StereoCalibration& calib) const {
    return max_depth_m > 0.0 ? max_depth_m : 40.0 * calib.baseline_m;
  }
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

/// Throws std::invalid_argument when the images are empty or inconsistent (sizes not positive,
/// bytes not width × height × 3), differ in size from each other or from the intrinsics, or the
/// calibration or params are invalid.
[[nodiscard]] Frame make_stereo_frame(const io::RgbImage& left, const io::RgbImage& right,
                                      const StereoCalibration& calib, const FrontEndParams& params = {},
                                      double timestamp_s = 0.0);

/// As make_stereo_frame, and also when the depth does not look like metres (check_depth_units).
[[nodiscard]] Frame make_rgbd_frame(const io::RgbImage& colour, const io::DepthImage& depth,
                                    const StereoCalibration& calib, const FrontEndParams& params = {},
                                    double timestamp_s = 0.0);

}  // namespace vbic::perception
