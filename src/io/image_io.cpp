// PNG/JPEG through OpenCV's codecs. Files are read into memory and decoded with cv::imdecode
// (so "cannot open" and "cannot decode" are told apart), and written by encoding to memory and
// handing the bytes to write_file_atomically(), so a failed write never leaves a partial file.
#include "image_codec.hpp"
#include "vbic/io/atomic_file.hpp"
#include "vbic/io/image.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <fstream>
#include <iterator>
#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace vbic::io {
namespace detail {

std::vector<std::uint8_t> read_file_bytes(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw std::runtime_error("image '" + path.string() + "': no such file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("image '" + path.string() + "': cannot open");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error("image '" + path.string() + "': read error");
  return bytes;
}

// What OpenCV would report only as its internal assertion text: an empty file, or a PNG whose
// header announces more pixels than anyone maps (65535 × 65535 on a few bytes of data).
void check_encoded_image(const std::vector<std::uint8_t>& bytes, const std::string& label) {
  if (bytes.empty()) throw std::runtime_error(label + ": empty file; expected a PNG or JPEG image");
  constexpr std::uint8_t kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (bytes.size() < 24 || !std::equal(kPng, kPng + 8, bytes.begin())) return;  // not PNG: OpenCV decides
  const auto be32 = [&](std::size_t at) {
    return (std::uint64_t{bytes[at]} << 24) | (std::uint64_t{bytes[at + 1]} << 16) | (std::uint64_t{bytes[at + 2]} << 8) |
           bytes[at + 3];
  };
  const std::uint64_t width = be32(16), height = be32(20);  // IHDR, the first chunk
  constexpr std::uint64_t kMaxPixels = std::uint64_t{1} << 26;  // 8192 × 8192
  if (width == 0 || height == 0 || width * height > kMaxPixels) {
    throw std::runtime_error(label + ": the PNG header gives " + std::to_string(width) + " x " + std::to_string(height) +
                             " pixels; expected a size > 0 of at most " + std::to_string(kMaxPixels) +
                             " pixels (8192 x 8192)");
  }
}

RgbImage decode_rgb(const std::vector<std::uint8_t>& bytes, const std::string& what) {
  check_encoded_image(bytes, "image '" + what + "'");
  cv::Mat bgr;
  try {
    bgr = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<std::uint8_t*>(bytes.data())),
                       cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("image '" + what + "': cannot decode (" + e.what() + ")");
  }
  if (bgr.empty()) throw std::runtime_error("image '" + what + "': not a readable image (corrupt or unsupported format)");
  RgbImage image;
  image.width = bgr.cols;
  image.height = bgr.rows;
  image.rgb.resize(static_cast<std::size_t>(bgr.cols) * bgr.rows * 3);
  cv::Mat rgb(bgr.rows, bgr.cols, CV_8UC3, image.rgb.data());  // view on our buffer
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return image;
}

}  // namespace detail

namespace {

void write_png(const std::filesystem::path& path, const cv::Mat& mat) {
  std::vector<std::uint8_t> png;
  bool ok = false;
  try {
    // zlib level 3: ~20 % smaller than OpenCV's default (level 1, RLE) at little extra time.
    ok = cv::imencode(".png", mat, png, {cv::IMWRITE_PNG_COMPRESSION, 3});
  } catch (const cv::Exception& e) {
    throw std::runtime_error("image '" + path.string() + "': PNG encoding failed (" + e.what() + ")");
  }
  if (!ok) throw std::runtime_error("image '" + path.string() + "': PNG encoding failed");
  write_file_atomically(
      path, [&](std::ostream& out) { out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size())); },
      /*binary=*/true);
}

void check_size(const std::filesystem::path& path, int width, int height, std::size_t got, std::size_t per_pixel,
                const char* buffer) {
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("image '" + path.string() + "': expected width, height > 0, got " + std::to_string(width) +
                                " x " + std::to_string(height));
  }
  const std::size_t expected = static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * per_pixel;
  if (got != expected) {
    throw std::invalid_argument("image '" + path.string() + "': " + buffer + " holds " + std::to_string(got) +
                                " values, expected " + std::to_string(expected) + " for " + std::to_string(width) + " x " +
                                std::to_string(height));
  }
}

void check_units(double units_per_metre) {
  if (!(units_per_metre > 0) || !std::isfinite(units_per_metre)) {
    throw std::invalid_argument("depth units_per_metre: expected a finite value > 0, got " + std::to_string(units_per_metre));
  }
}

// A depth file's pixels as stored, which must be of `type` (`expected` says so in the message).
cv::Mat decode_depth(const std::vector<std::uint8_t>& bytes, const std::filesystem::path& path, int type, const char* expected) {
  cv::Mat raw;
  try {
    raw = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<std::uint8_t*>(bytes.data())),
                       cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("depth image '" + path.string() + "': cannot decode (" + e.what() + ")");
  }
  if (raw.empty()) throw std::runtime_error("depth image '" + path.string() + "': not a readable image");
  if (raw.type() != type) {
    throw std::runtime_error("depth image '" + path.string() + "': expected " + expected + ", got " + std::to_string(raw.channels()) +
                             " channel(s) of " + std::to_string(8 * raw.elemSize1()) + " bits");
  }
  return raw;
}

}  // namespace

RgbImage read_rgb_image(const std::filesystem::path& path) {
  return detail::decode_rgb(detail::read_file_bytes(path), path.string());
}

void write_rgb_png(const std::filesystem::path& path, const RgbImage& image) {
  check_size(path, image.width, image.height, image.rgb.size(), 3, "rgb");
  const cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  write_png(path, bgr);
}

void write_depth_png(const std::filesystem::path& path, const DepthImage& depth, double units_per_metre) {
  check_units(units_per_metre);
  check_size(path, depth.width, depth.height, depth.depth_m.size(), 1, "depth_m");
  cv::Mat raw(depth.height, depth.width, CV_16UC1);
  for (int v = 0; v < depth.height; ++v) {
    auto* row = raw.ptr<std::uint16_t>(v);
    for (int u = 0; u < depth.width; ++u) {
      // NaN, negative and out-of-range depths mean "not measured", as in the TUM/Kinect files.
      const double units = std::round(static_cast<double>(depth.at(u, v)) * units_per_metre);
      const bool valid = std::isfinite(units) && units > 0 && units <= std::numeric_limits<std::uint16_t>::max();
      row[u] = valid ? static_cast<std::uint16_t>(units) : std::uint16_t{0};
    }
  }
  write_png(path, raw);
}

DepthImage read_depth_png(const std::filesystem::path& path, double units_per_metre) {
  check_units(units_per_metre);
  const std::vector<std::uint8_t> bytes = detail::read_file_bytes(path);
  detail::check_encoded_image(bytes, "depth image '" + path.string() + "'");
  const cv::Mat raw = decode_depth(bytes, path, CV_16UC1, "a single-channel 16-bit image");
  DepthImage depth;
  depth.width = raw.cols;
  depth.height = raw.rows;
  depth.depth_m.resize(static_cast<std::size_t>(raw.cols) * raw.rows);
  for (int v = 0; v < raw.rows; ++v) {
    const auto* row = raw.ptr<std::uint16_t>(v);
    for (int u = 0; u < raw.cols; ++u) depth.at(u, v) = static_cast<float>(row[u] / units_per_metre);
  }
  return depth;
}

void write_depth_tiff(const std::filesystem::path& path, const DepthImage& depth) {
  check_size(path, depth.width, depth.height, depth.depth_m.size(), 1, "depth_m");
  const cv::Mat mat(depth.height, depth.width, CV_32FC1, const_cast<float*>(depth.depth_m.data()));
  std::vector<std::uint8_t> tiff;
  bool ok = false;
  try {
    ok = cv::imencode(".tiff", mat, tiff);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("depth image '" + path.string() + "': TIFF encoding failed (" + e.what() + ")");
  }
  if (!ok) throw std::runtime_error("depth image '" + path.string() + "': TIFF encoding failed");
  write_file_atomically(
      path, [&](std::ostream& out) { out.write(reinterpret_cast<const char*>(tiff.data()), static_cast<std::streamsize>(tiff.size())); },
      /*binary=*/true);
}

DepthImage read_depth_tiff(const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = detail::read_file_bytes(path);
  if (bytes.empty()) throw std::runtime_error("depth image '" + path.string() + "': empty file; expected a 32-bit float TIFF");
  const cv::Mat raw = decode_depth(bytes, path, CV_32FC1, "a single-channel 32-bit float image");
  DepthImage depth;
  depth.width = raw.cols;
  depth.height = raw.rows;
  depth.depth_m.resize(static_cast<std::size_t>(raw.cols) * raw.rows);
  for (int v = 0; v < raw.rows; ++v) std::copy_n(raw.ptr<float>(v), raw.cols, depth.depth_m.begin() + static_cast<std::ptrdiff_t>(v) * raw.cols);
  return depth;
}

}  // namespace vbic::io
