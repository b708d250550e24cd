#pragma once
/// \file
/// Undistortion and stereo rectification of images as cameras deliver them (distorted, a pair
/// not rectified), before the front end: the rectified pinhole StereoCalibration the mapper
/// takes, and the images remapped to it. OpenCV computes the rectification once
/// (cv::stereoRectify, cv::fisheye::stereoRectify for equidistant lenses, or the file's own
/// R and P when it gives them) and the maps once (cv::initUndistortRectifyMap); each frame is
/// then one cv::remap per image.
///
/// Frames: L is the raw left camera (the one the calibration and a ground truth describe), Q the
/// rectified left camera the mapper sees. They share their optical centre; Q is L turned by
/// R_LQ. A trajectory or map the mapper gives in Q's frames is turned back into L's by
/// to_left_camera().
///
///     const io::RigCalibration rig = io::read_calibration({"camchain.yaml"});
///     const perception::ImageRectifier rectifier(rig, perception::CameraKind::stereo);
///     perception::MappingSession session(rectifier.calibration(), params);
///     session.add_frame(rectifier.rectify(std::move(raw_images)));
#include "vbic/geometry/se3.hpp"
#include "vbic/io/calibration.hpp"
#include "vbic/perception/camera_images.hpp"
#include "vbic/perception/mapping_session.hpp"
#include "vbic/perception/stereo_calibration.hpp"

#include <memory>
#include <string>

namespace vbic::perception {

struct ImageRectifierParams {
  /// The rectified camera keeps the raw left camera's focal length (the smaller of fx, fy) and
  /// image size, its principal point at the image centre, when every pixel of both rectified
  /// images then sees into its raw image: the mapper keeps the resolution the lens gave (OpenCV's
  /// alpha = 0 zooms out barrel-distorted images, 6 % on EuRoC-like lenses). Otherwise, or when
  /// false, OpenCV's own choice for `alpha`.
  bool keep_focal_length = true;
  /// OpenCV's free scaling: 0 keeps only valid pixels in the rectified images (no black border),
  /// 1 keeps every source pixel. In [0, 1].
  double alpha = 0.0;
};

class ImageRectifier {
 public:
  /// `camera` stereo rectifies the pair (the rig must have a right camera); rgbd undistorts the
  /// left (colour) camera alone, and the depth image registered to it with the same map
  /// (bilinear where the four neighbours agree within 1 %, else the nearest pixel: depths are
  /// not blended across edges). Throws std::invalid_argument for
  /// a camera model that is not finite or out of range (sizes in [1, 65536], focal lengths in
  /// (0, 1e6], the coefficient count of its model), a stereo rig without a right camera, cameras
  /// of different sizes or lens models, a pair
  /// whose rectification is not horizontal (the right camera not beside the left), or params
  /// out of range.
  ImageRectifier(const io::RigCalibration& rig, CameraKind camera, const ImageRectifierParams& params = {});
  ~ImageRectifier();
  ImageRectifier(ImageRectifier&&) noexcept;
  ImageRectifier& operator=(ImageRectifier&&) noexcept;

  /// The rectified pinhole camera (and baseline, metres) the remapped images follow. For RGB-D
  /// the baseline is the rig's (a virtual one, 0 when the file gives none).
  [[nodiscard]] const StereoCalibration& calibration() const;
  /// True when the images pass through unchanged (undistorted, and a pair already rectified).
  [[nodiscard]] bool identity() const;
  /// R_LQ: the rectified left camera Q in the raw left camera L (a pure rotation).
  [[nodiscard]] const Eigen::Matrix3d& R_LQ() const;
  /// One line for a log: the lens models and what is done ("radial-tangential pair rectified
  /// by cv::stereoRectify, 640x480 → fx 455.2, baseline 0.0500 m").
  [[nodiscard]] const std::string& description() const;

  /// The images remapped (bilinear for colour; depth as above). Throws std::invalid_argument
  /// when an image is missing or its size is not the calibration's.
  [[nodiscard]] CameraImages rectify(CameraImages images) const;

  /// A pose of Q's map frame (the first rectified camera's) as one of L's: X_L0 Lk = R · X_Q0 Qk · Rᵀ
  /// with R = (R_LQ, 0); and a point p_Q0 as p_L0 = R_LQ p_Q0.
  [[nodiscard]] geometry::Posed to_left_camera(const geometry::Posed& X_Q0Q) const;
  [[nodiscard]] Eigen::Vector3d to_left_camera(const Eigen::Vector3d& p_Q0) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vbic::perception
