#pragma once
// Internal: readers for the cloud formats. Each validates as it reads and throws
// std::runtime_error with a message (without the file name, which the caller adds).
// They are our own because PCL's readers crash on malformed files instead of reporting them.

#include "vbic/geometry/point_cloud.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vbic::io::detail {

geometry::PointCloud parse_ply(std::string_view bytes);
geometry::PointCloud parse_pcd(std::string_view bytes);
geometry::PointCloud parse_xyz(std::string_view text);

// The whitespace-separated words of a header line.
[[nodiscard]] std::vector<std::string_view> split_words(std::string_view line);

// Text from a file as it may be quoted in a message: at most `max` characters, each control or
// non-ASCII byte shown as '?', "..." when cut.
[[nodiscard]] std::string printable(std::string_view text, std::size_t max);

// A header count: the whole token in decimal digits, fitting in 64 bits. `>>` would stop at the
// first non-digit and take "1e3", "1,2" or "1e-320" for 1; those are errors here.
[[nodiscard]] std::optional<std::uint64_t> parse_count(std::string_view token);

// Checks a whole PLY mesh before assimp reads it: the header (magic, format, elements and
// properties, the 'end_header' line), the counts against the file's length, then every value:
// finite, list lengths whole, each face a polygon (3 or more indices) of existing vertices.
// Throws std::runtime_error naming the header line or the item. assimp's PLY reader (5.2.5)
// hangs on a header without 'end_header' and aborts (ai_assert) on faces of fewer than 3
// indices.
void validate_ply_mesh(std::string_view bytes);

// Scalar types shared by PLY and PCD: reads one value of `type` at `p` as a double.
enum class ScalarType { i8, u8, i16, u16, i32, u32, i64, u64, f32, f64 };
[[nodiscard]] std::size_t scalar_size(ScalarType type);
[[nodiscard]] double read_scalar(const char* p, ScalarType type, bool big_endian);

}  // namespace vbic::io::detail
