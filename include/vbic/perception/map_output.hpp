#pragma once
/// \file
/// Writing the mapper's results: camera trajectories in the TUM RGB-D format and the map as PLY.
/// Every file is written atomically (io/atomic_file.hpp): a reader sees the old file or the new.

#include "vbic/perception/feature_mapper.hpp"

#include <filesystem>
#include <string_view>
#include <vector>

namespace vbic::perception {

/// One line per frame tracked `ok`: `t tx ty tz qx qy qz qw` (seconds, metres, unit quaternion of
/// R_MC with qw ≥ 0), the camera C in the map frame M; lost or uninitialised frames are left out,
/// as the TUM tools expect. Throws std::invalid_argument, writing nothing, when an ok pose or
/// its time is not finite, and std::runtime_error when the file cannot be written.
void write_tum_trajectory(const std::filesystem::path& path, const std::vector<TrajectoryPose>& trajectory);

/// The keyframe poses, same format (and the same exceptions, for every keyframe).
void write_tum_keyframes(const std::filesystem::path& path, const std::vector<KeyframePose>& keyframes);

/// ASCII PLY, one vertex per point: `x y z` (double, metres), `observations` (int: keyframes
/// that saw it) and `view_x view_y view_z` (float: the mean unit viewing direction, camera to
/// point). Deliberately not named nx/ny/nz: it is not a surface normal. `vbic project` reads it
/// (it ignores the extra properties). `frame` names the frame the points are in, for the file's
/// comment line: M (the first camera) as the mapper gives them, or another frame they were moved
/// to. Throws std::invalid_argument for a `frame` with a line break or a point that is not
/// finite, std::runtime_error when the file cannot be written.
void write_map_ply(const std::filesystem::path& path, const std::vector<MappedPoint>& points,
                   std::string_view frame = "map frame M = first camera");

}  // namespace vbic::perception
