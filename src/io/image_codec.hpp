#pragma once
// Private to vbic::io: decoding images held in memory (files and textures embedded in glTF),
// shared by image_io.cpp and mesh_io.cpp so that OpenCV stays inside image_io.cpp.

#include "vbic/io/image.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace vbic::io::detail {

/// Decodes an 8-bit PNG/JPEG/... held in `bytes` to RGB (grey expanded, alpha dropped).
/// Throws std::runtime_error with `what` (the file or texture name) when it cannot be decoded.
RgbImage decode_rgb(const std::vector<std::uint8_t>& bytes, const std::string& what);

/// The whole file as bytes; throws std::runtime_error naming `path` when it cannot be read.
std::vector<std::uint8_t> read_file_bytes(const std::filesystem::path& path);

}  // namespace vbic::io::detail
