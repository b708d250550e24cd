#pragma once
/// \file
/// The plan as a point cloud viewers open beside the map (CloudCompare, MeshLab, pcl_viewer):
/// a binary PLY of the footpoints with their normals, their sample index and status, written by
/// `vbic run` as `footpoints.ply` next to `map.ply`.

#include "vbic/planning/footpoint.hpp"

#include <filesystem>
#include <vector>

namespace vbic::io {

/// Writes one vertex per footpoint that has a position (float x, y, z, nx, ny, nz; int sample,
/// the index in `footpoints`; uchar status, planning::FootpointStatus; float normal_sigma_deg),
/// binary little-endian, atomically (the file appears whole or not at all). A footpoint without
/// a position (a miss) has no vertex; one with a position but no normal gets a zero normal.
/// Throws std::invalid_argument for a position beyond ±geometry::kMaxCoordinate_m (naming its
/// index), std::runtime_error when the file cannot be written.
void write_footpoints_ply(const std::filesystem::path& path, const std::vector<planning::Footpoint>& footpoints);

}  // namespace vbic::io
