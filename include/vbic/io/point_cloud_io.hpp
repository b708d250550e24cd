#pragma once
/// \file
/// Reading and writing point clouds: PLY (ASCII and binary), PCD, and XYZ text.

#include "vbic/geometry/point_cloud.hpp"

#include <cstddef>
#include <filesystem>

namespace vbic::io {

/// Reads the x, y, z of every point of `path`, chosen by extension: `.ply` (ASCII or binary),
/// `.pcd` (ascii, binary, binary_compressed), `.xyz` or `.txt` (whitespace- or comma-separated
/// x y z per line; blank lines and `#` comments allowed; extra columns ignored); the readers are
/// the project's own. Throws std::runtime_error naming the file and the problem (missing,
/// unreadable, unknown extension, a malformed header line N — every count must be a whole token
/// of digits, and the counts times the item sizes must fit in the file —, malformed line N, no
/// points, a coordinate at point N that is not finite or beyond ±geometry::kMaxCoordinate_m).
/// A point whose x, y and z are all NaN is a missing pixel of an organized cloud (a depth
/// camera's, as PCL writes it): it is left out, not an error (read_point_cloud_file counts them).
[[nodiscard]] geometry::PointCloud read_point_cloud(const std::filesystem::path& path);

struct PointCloudFile {
  geometry::PointCloud cloud;
  std::size_t missing_points = 0;  ///< all-NaN points left out (an organized cloud's pixels without depth)
};
/// As read_point_cloud(), with the count of missing points.
[[nodiscard]] PointCloudFile read_point_cloud_file(const std::filesystem::path& path);

/// Writes a binary little-endian PLY with float x, y, z. The file appears complete or not at
/// all: it is written beside the target and renamed over it. Throws std::invalid_argument, before
/// writing, for a point that is not finite or beyond ±geometry::kMaxCoordinate_m (naming it), and
/// std::runtime_error when the file cannot be written.
void write_point_cloud_ply(const std::filesystem::path& path, const geometry::PointCloud& cloud);

}  // namespace vbic::io
