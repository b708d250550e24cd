#pragma once
/// \file
/// Camera calibrations as people have them: vbic's flat YAML, ORB-SLAM2/3 settings files
/// (OpenCV `%YAML:1.0`), ROS `camera_info` YAML (one file per camera), Kalibr `camchain.yaml`
/// and EuRoC `sensor.yaml` files, read into one model: per camera the pinhole intrinsics, the
/// resolution and a lens distortion; for a pair, where the second camera is; optionally the
/// rectification the file already prescribes; the depth scale of an RGB-D camera.
///
/// The images such a calibration describes may be distorted and, for a pair, unrectified:
/// perception::ImageRectifier (vbic/perception/image_rectifier.hpp) undistorts and rectifies
/// them into the rectified pinhole pair the mapper takes.
///
/// Camera frames follow OpenCV (x right, y down, z forward; pixel centres at integers). Every
/// error is a std::runtime_error naming the file, the key and what was expected.

#include "vbic/geometry/se3.hpp"

#include <Eigen/Core>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace vbic::io {

/// Lens models, with the coefficient orders of OpenCV (and of every format read here).
enum class DistortionModel {
  none,                  ///< no coefficients
  radial_tangential,     ///< k1 k2 p1 p2 [k3 [k4 k5 k6]]: 4, 5 or 8 (OpenCV's, ROS plumb_bob / rational_polynomial, Kalibr radtan)
  equidistant,           ///< k1 k2 k3 k4 (OpenCV's cv::fisheye, Kannala–Brandt; ROS / Kalibr equidistant)
};

/// "none", "radial-tangential", "equidistant".
[[nodiscard]] const char* to_string(DistortionModel model);

/// One camera: the pinhole part (pixels) and its distortion.
struct CameraModel {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  DistortionModel distortion = DistortionModel::none;
  std::vector<double> coefficients;  ///< in the model's order; empty for none

  /// True when no coefficient is non-zero (the image is an undistorted pinhole image).
  [[nodiscard]] bool undistorted() const;
  /// K = [fx 0 cx; 0 fy cy; 0 0 1].
  [[nodiscard]] Eigen::Matrix3d K() const;
};

/// A rectification the file itself prescribes (ROS `rectification_matrix` and
/// `projection_matrix`; ORB-SLAM2's LEFT.R / LEFT.P): R rotates the camera's frame into the
/// rectified one (p_rect = R p_cam), P projects rectified points to rectified pixels (for the
/// right camera of a pair P(0, 3) = −fx' b).
struct GivenRectification {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 3, 4> P = Eigen::Matrix<double, 3, 4>::Zero();
};

struct RigCalibration {
  /// "vbic", "orb-slam2", "orb-slam3", "ros", "kalibr" or "euroc": what was detected.
  std::string format;
  std::vector<std::filesystem::path> files;  ///< the files read, for messages

  CameraModel left;                  ///< cam0: the left camera of a pair, the colour one of RGB-D
  std::optional<CameraModel> right;  ///< cam1, for a pair
  /// The right camera in the left one's frame (ORB-SLAM3's T_c1_c2, the inverse of Kalibr's
  /// T_cn_cnm1, T_BS0⁻¹ T_BS1 of EuRoC). For a pair the file gives only by its baseline
  /// (vbic's `baseline`, ORB-SLAM2's Camera.bf), a translation b along x. Unset without a pair.
  std::optional<geometry::Posed> X_LR;
  /// The left camera in the body frame (EuRoC's T_BS of cam0), when the file says.
  std::optional<geometry::Posed> X_BL;
  /// When the file prescribes the rectification (both set for a pair, `left_rect` alone for
  /// one camera), it is used as given instead of being computed.
  std::optional<GivenRectification> left_rect, right_rect;
  std::optional<double> depth_scale;  ///< depth PNG value per metre (ORB-SLAM's DepthMapFactor, ...)

  /// True when the images need no remapping: every camera undistorted, and a pair (if any)
  /// already rectified (same intrinsics, the right camera a pure +x translation of the left).
  [[nodiscard]] bool rectified_pinhole() const;
  /// The baseline of a rectified pinhole pair (|X_LR.translation()|); 0 without a pair.
  [[nodiscard]] double baseline_m() const;
};

/// Reads a calibration from one or two files, or from a EuRoC dataset folder, detecting the
/// format by content:
///  - an OpenCV file (`%YAML:1.0`) or one with `Camera.fx` / `Camera1.fx`: ORB-SLAM2/3 settings
///    (Camera.fx fy cx cy, k1 k2 p1 p2 [k3], width, height, bf, DepthMapFactor; ORB-SLAM3's
///    Camera.type PinHole / KannalaBrandt8 / Rectified, Camera1.*, Camera2.*, Stereo.T_c1_c2,
///    Stereo.b, RGBD.DepthMapFactor; ORB-SLAM2's LEFT.K D R P and RIGHT.* rectification);
///  - `camera_matrix`: ROS camera_info (image_width, image_height, distortion_model plumb_bob,
///    rational_polynomial or equidistant, distortion_coefficients, rectification_matrix,
///    projection_matrix), one file per camera: a second file is the right camera;
///  - `cam0:` with `intrinsics`: Kalibr camchain (pinhole; radtan, equidistant or none;
///    resolution; cam1's T_cn_cnm1);
///  - `T_BS` with `intrinsics`: EuRoC sensor.yaml (a second file is cam1; a folder holding
///    mav0/ reads mav0/cam0 and cam1 or depth0);
///  - `fx`: vbic's flat YAML (read_camera_calibration in image_sequence.hpp).
/// Values are checked: whole positive sizes up to 65536, focal lengths in (0, 1e6] px, the
/// principal point inside the image, the coefficient count the model needs, finite numbers,
/// rotations orthonormal, depth scale > 0. Throws std::runtime_error naming the file and key.
[[nodiscard]] RigCalibration read_calibration(const std::vector<std::filesystem::path>& paths);

}  // namespace vbic::io
