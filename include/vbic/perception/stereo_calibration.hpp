#pragma once
/// \file
/// The calibration of a rectified stereo pair or an RGB-D camera, with the sanity checks on units
/// that catch the usual mistakes (a baseline in millimetres, a depth scale off by 1000).

#include "vbic/geometry/pinhole_camera.hpp"
#include "vbic/io/image.hpp"

#include <string>

namespace vbic::perception {

/// Intrinsics of the left (or only) camera and the baseline b (metres) between the rectified left
/// and right cameras; the right camera is at X_WC · (I, (b, 0, 0)). For RGB-D, b is a *virtual*
/// baseline: depth Z becomes u_R = u − fx b / Z, and b sets how much the bundle adjustment trusts
/// depth relative to pixels (ORB-SLAM2 uses fx · b ≈ 40 px for the Kinect).
struct StereoCalibration {
  geometry::PinholeIntrinsics intrinsics;
  double baseline_m = 0.0;

  [[nodiscard]] double bf() const { return intrinsics.fx * baseline_m; }

  /// Throws std::invalid_argument for bad intrinsics, or a baseline that is not finite, not
  /// positive or outside [1 mm, 2 m] (the message says when it looks like millimetres).
  void validate() const;
};

/// Checks that a depth image holds metres: returns an empty string when the median valid depth is
/// within [0.05 m, 50 m], else a message saying what the values look like (millimetres, a TUM
/// depth PNG read without its scale of 5000, ...). All-zero depth gives a message too.
[[nodiscard]] std::string check_depth_units(const io::DepthImage& depth);

}  // namespace vbic::perception
