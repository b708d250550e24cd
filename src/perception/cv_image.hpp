#pragma once
// Private: io images as OpenCV matrices. OpenCV stays in src/perception (style: no OpenCV in
// public headers).

#include "vbic/geometry/pinhole_camera.hpp"
#include "vbic/io/image.hpp"
#include "vbic/perception/frame.hpp"
#include "vbic/perception/orb_features.hpp"

#include <opencv2/core.hpp>

#include <stdexcept>
#include <string>
#include <vector>

namespace vbic::perception::detail {

inline void check_rgb(const io::RgbImage& image, const char* what) {
  // Sizes are checked positive first: (size_t)(−2) · (−2) · 3 wraps round to 12.
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) * 3) {
    throw std::invalid_argument(std::string(what) + ": empty or inconsistent RGB image (" +
                                std::to_string(image.width) + " x " + std::to_string(image.height) + ", " +
                                std::to_string(image.rgb.size()) + " bytes)");
  }
}

/// 8-bit grey copy (ITU-R BT.601 weights, as cv::cvtColor).
cv::Mat to_grey(const io::RgbImage& image);

/// extract_orb on an 8-bit grey image (params already validated).
std::vector<Feature> extract_orb_grey(const cv::Mat& grey, const OrbParams& params);

/// Throws std::invalid_argument naming `what` when an image's size differs from the intrinsics'.
inline void check_image_size(const geometry::PinholeIntrinsics& K, int width, int height, const char* what) {
  if (width != K.width || height != K.height) {
    throw std::invalid_argument(std::string(what) + ": image is " + std::to_string(width) + " x " +
                                std::to_string(height) + ", the intrinsics say " + std::to_string(K.width) + " x " +
                                std::to_string(K.height));
  }
}

}  // namespace vbic::perception::detail
