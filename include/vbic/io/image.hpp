#pragma once
/// \file
/// Plain image containers shared by the renderer, the image dumps and the mapping front end,
/// and their PNG files. Rows are stored top row first (v down, OpenCV convention), pixel
/// centres at integer coordinates.

#include <cstdint>
#include <filesystem>
#include <vector>

namespace vbic::io {

/// 8-bit RGB, row-major, 3 bytes per pixel.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;

  [[nodiscard]] bool empty() const { return width == 0 || height == 0; }
  [[nodiscard]] std::uint8_t* pixel(int u, int v) { return rgb.data() + 3 * (static_cast<std::size_t>(v) * width + u); }
  [[nodiscard]] const std::uint8_t* pixel(int u, int v) const {
    return rgb.data() + 3 * (static_cast<std::size_t>(v) * width + u);
  }
};

/// Metric depth along the optical axis (Z in the camera frame, metres); 0 where nothing was seen.
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<float> depth_m;

  [[nodiscard]] bool empty() const { return width == 0 || height == 0; }
  [[nodiscard]] float at(int u, int v) const { return depth_m[static_cast<std::size_t>(v) * width + u]; }
  [[nodiscard]] float& at(int u, int v) { return depth_m[static_cast<std::size_t>(v) * width + u]; }
};

/// Reads an 8-bit PNG/JPEG (grey or colour; alpha dropped). Throws std::runtime_error naming
/// the file when it cannot be read or decoded.
[[nodiscard]] RgbImage read_rgb_image(const std::filesystem::path& path);

/// Writes a colour PNG atomically (temporary file, then rename). Throws on failure or an
/// inconsistent image (size does not match width × height × 3).
void write_rgb_png(const std::filesystem::path& path, const RgbImage& image);

/// Depth as a 16-bit PNG holding round(Z · `units_per_metre`) (1000: millimetres, the default
/// dump; 5000: the TUM RGB-D layout); 0 = no depth, values beyond 65535 are written as 0.
void write_depth_png(const std::filesystem::path& path, const DepthImage& depth, double units_per_metre = 1000.0);

/// Reads a 16-bit depth PNG written with `units_per_metre` back to metres. Throws when the
/// file is not a single-channel 16-bit image.
[[nodiscard]] DepthImage read_depth_png(const std::filesystem::path& path, double units_per_metre = 1000.0);

/// Depth as a single-channel 32-bit float TIFF in metres: every value exactly as held (where
/// a 16-bit PNG rounds to its unit), for recordings that must replay bit for bit. Written
/// atomically; throws on failure or an inconsistent image.
void write_depth_tiff(const std::filesystem::path& path, const DepthImage& depth);
/// Reads what write_depth_tiff() wrote. Throws std::runtime_error naming the file when it is
/// not a single-channel 32-bit float image.
[[nodiscard]] DepthImage read_depth_tiff(const std::filesystem::path& path);

}  // namespace vbic::io
