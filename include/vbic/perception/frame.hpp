#pragma once
/// \file
/// A camera frame as the mapper sees it: ORB keypoints with descriptors and, where the stereo or
/// RGB-D front end found one, a right-image coordinate u_R (the "stereo" measurement).
///
/// Pixel coordinates follow geometry/pinhole_camera.hpp (u right, v down, pixel centres at
/// integers). For a point at depth Z in the left camera C, u_R = u − fx · b / Z, with b the
/// (real or virtual, for RGB-D) baseline of the StereoCalibration the frame was made with.

#include <Eigen/Core>

#include <array>
#include <bit>
#include <cstdint>
#include <vector>

namespace vbic::perception {

/// A 256-bit rBRIEF descriptor.
using Descriptor = std::array<std::uint8_t, 32>;

/// Number of differing bits of two descriptors, 0–256.
[[nodiscard]] inline int hamming_distance(const Descriptor& a, const Descriptor& b) {
  int d = 0;
  for (std::size_t i = 0; i < a.size(); i += 8) {
    std::uint64_t x = 0, y = 0;
    for (std::size_t k = 0; k < 8; ++k) {
      x |= static_cast<std::uint64_t>(a[i + k]) << (8 * k);
      y |= static_cast<std::uint64_t>(b[i + k]) << (8 * k);
    }
    d += std::popcount(x ^ y);
  }
  return d;
}

struct Feature {
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  ///< left-image pixel (level-0 coordinates)
  int octave = 0;                                ///< pyramid level it was detected at
  float angle_deg = 0.0f;                        ///< orientation, degrees
  float response = 0.0f;                         ///< corner score (Harris)
  Descriptor descriptor{};
  /// Right-image u of the same point on the same row, or a negative value for "mono only".
  double u_right = -1.0;
  /// Depth Z along z_C (metres), > 0 where u_right is valid, else 0.
  double depth_m = 0.0;

  [[nodiscard]] bool has_stereo() const { return depth_m > 0.0; }
};

/// The features of one image (stereo pair or RGB-D view).
struct Frame {
  double timestamp_s = 0.0;
  std::vector<Feature> features;
  /// Scale of each pyramid level relative to level 0 (1, 1.2, 1.44, …); measurement noise of a
  /// feature at octave o is taken as scale[o] pixels.
  std::vector<double> level_scale;

  [[nodiscard]] int stereo_count() const {
    int n = 0;
    for (const Feature& f : features) n += f.has_stereo() ? 1 : 0;
    return n;
  }
};

/// Far beyond any image, and where pixel coordinates still convert to grid cells as integers.
inline constexpr double kMaxFeatureCoordinate_px = 1e6;

/// Throws std::invalid_argument naming the first bad value of a frame made by hand: a non-finite
/// timestamp, a level scale that is not finite and > 0, or a feature whose uv is not finite or
/// beyond ±kMaxFeatureCoordinate_px, whose octave is negative or (with level_scale given) not one
/// of its levels, whose depth is negative or not finite, or whose u_right is not finite. The front
/// ends make valid frames; FeatureMapper::track checks every frame it is given.
void validate(const Frame& frame);

}  // namespace vbic::perception
