#pragma once
/// \file
/// The frame folder layout that `vbic render` and the simulator's frame dumps write (README
/// "Rendered frames"): colour/NNNNNN.png, right/NNNNNN.png (stereo), depth/NNNNNN.png (16-bit),
/// poses.txt (TUM: `t tx ty tz qx qy qz qw`, X_WC of the colour camera) and camera.yaml.

#include "vbic/geometry/pinhole_camera.hpp"
#include "vbic/geometry/se3.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace vbic::io {

struct FrameFolderCamera {
  geometry::PinholeIntrinsics intrinsics;
  double baseline_m = 0.0;      ///< right camera at +x_C of the colour one; 0 without a pair
  double depth_scale = 1000.0;  ///< depth PNG value per metre
  std::string mode = "mono";    ///< mono | stereo | rgbd
};

/// NNNNNN.png for frame k (more digits beyond 999999). Throws std::invalid_argument for k < 0.
[[nodiscard]] std::string frame_file_name(int k);

/// camera.yaml: mode, width, height, fx, fy, cx, cy, baseline, depth_scale. Written atomically.
/// Throws std::invalid_argument for invalid intrinsics, a baseline that is not finite and >= 0, a
/// depth_scale that is not finite and > 0, or a mode other than mono, stereo, rgbd.
void write_camera_yaml(const std::filesystem::path& path, const FrameFolderCamera& camera);

/// A TUM trajectory file of poses (X_WC), one line per time stamp, with a header comment.
/// Throws std::invalid_argument when the sizes differ, a time is not finite or a pose is not a
/// finite rigid motion (naming its index). Written atomically.
void write_tum_poses(const std::filesystem::path& path, const std::vector<double>& t_s,
                     const std::vector<geometry::Posed>& X_WC);

}  // namespace vbic::io
