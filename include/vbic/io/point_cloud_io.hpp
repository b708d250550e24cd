#pragma once
/// \file
/// Reading and writing point clouds: PLY (ASCII and binary), PCD, and XYZ text.

#include "vbic/geometry/point_cloud.hpp"

#include <filesystem>

namespace vbic::io {

/// Reads the x, y, z of every point of `path`, chosen by extension: `.ply` (ASCII or binary,
/// via PCL), `.pcd` (via PCL), `.xyz` or `.txt` (whitespace- or comma-separated x y z per line;
/// blank lines and `#` comments allowed; extra columns ignored). Throws std::runtime_error
/// naming the file and the problem (missing, unreadable, malformed line N, no points,
/// non-finite coordinate at point N, unknown extension).
[[nodiscard]] geometry::PointCloud read_point_cloud(const std::filesystem::path& path);

/// Writes a binary little-endian PLY with float x, y, z. The file appears complete or not at
/// all: it is written beside the target and renamed over it. Throws std::runtime_error.
void write_point_cloud_ply(const std::filesystem::path& path, const geometry::PointCloud& cloud);

}  // namespace vbic::io
