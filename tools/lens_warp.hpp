#pragma once
// Renders through a lens: the pinhole image of a wider canvas warped into the distorted image a
// camera with radial-tangential or equidistant distortion takes (render_scan, tools only).
//
// For each pixel of the distorted image the undistorted ray is found by inverting the lens model
// (Newton's method on the model OpenCV uses: cv::projectPoints, cv::fisheye::projectPoints), and
// the pinhole render is sampled there (cv::remap, bilinear; depth bilinear on smooth surfaces,
// the nearest pixel across edges). With
// `supersample` s > 1 the canvas is rendered s times finer and the distorted image is made at s
// times its resolution, then averaged over each pixel's s x s block (cv::resize, INTER_AREA), as a
// sensor integrates over its pixels: the warp's bilinear sampling alone would blur a
// 1:1 render, which the undistorted twin it is compared with does not suffer.
#include "vbic/geometry/pinhole_camera.hpp"
#include "vbic/io/calibration.hpp"
#include "vbic/io/image.hpp"

#include <memory>

namespace vbic::tools {

class LensWarp {
 public:
  /// `camera`: the distorted camera (its K, size and coefficients). Finds the pinhole canvas
  /// (same focal lengths, wider) that covers every ray the distorted image sees.
  explicit LensWarp(const io::CameraModel& camera, int supersample = 2);
  ~LensWarp();
  /// The pinhole camera to render at.
  [[nodiscard]] const geometry::PinholeIntrinsics& canvas() const;
  [[nodiscard]] io::RgbImage warp(const io::RgbImage& pinhole) const;
  [[nodiscard]] io::DepthImage warp(const io::DepthImage& pinhole) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vbic::tools
