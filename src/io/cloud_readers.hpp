#pragma once
// Internal: readers for the cloud formats. Each validates as it reads and throws
// std::runtime_error with a message (without the file name, which the caller adds).
// They are our own because PCL's readers crash on malformed files instead of reporting them.

#include "vbic/geometry/point_cloud.hpp"

#include <string_view>

namespace vbic::io::detail {

geometry::PointCloud parse_ply(std::string_view bytes);
geometry::PointCloud parse_pcd(std::string_view bytes);
geometry::PointCloud parse_xyz(std::string_view text);

// Scalar types shared by PLY and PCD: reads one value of `type` at `p` as a double.
enum class ScalarType { i8, u8, i16, u16, i32, u32, i64, u64, f32, f64 };
[[nodiscard]] std::size_t scalar_size(ScalarType type);
[[nodiscard]] double read_scalar(const char* p, ScalarType type, bool big_endian);

}  // namespace vbic::io::detail
