#include "vbic/perception/map_output.hpp"

#include "vbic/io/atomic_file.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <ostream>
#include <stdexcept>
#include <string>

namespace vbic::perception {

namespace {

void write_pose_line(std::ostream& out, double t, const geometry::Posed& X_MC) {
  Eigen::Quaterniond q(X_MC.linear());
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // one of the two equal quaternions, for stable files
  const Eigen::Vector3d p = X_MC.translation();
  char line[256];
  std::snprintf(line, sizeof line, "%.6f %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", t, p.x(), p.y(), p.z(), q.x(), q.y(),
                q.z(), q.w());
  out << line;
}

// A line the TUM tools (and our readers) can read back: finite numbers, a rotation.
void check_pose(const char* who, const char* what, std::size_t k, double t, const geometry::Posed& X) {
  if (!std::isfinite(t) || !X.matrix().allFinite()) {
    throw std::invalid_argument(std::string(who) + ": " + what + " " + std::to_string(k) + " is not finite");
  }
}

}  // namespace

void write_tum_trajectory(const std::filesystem::path& path, const std::vector<TrajectoryPose>& trajectory) {
  for (std::size_t k = 0; k < trajectory.size(); ++k) {
    if (trajectory[k].status == TrackingStatus::ok) check_pose("write_tum_trajectory", "pose", k, trajectory[k].timestamp_s, trajectory[k].X_MC);
  }
  io::write_file_atomically(path, [&](std::ostream& out) {
    out << "# timestamp tx ty tz qx qy qz qw (camera in the map frame = first camera; vbic)\n";
    for (const TrajectoryPose& pose : trajectory) {
      if (pose.status == TrackingStatus::ok) write_pose_line(out, pose.timestamp_s, pose.X_MC);
    }
  });
}

void write_tum_keyframes(const std::filesystem::path& path, const std::vector<KeyframePose>& keyframes) {
  for (std::size_t k = 0; k < keyframes.size(); ++k) check_pose("write_tum_keyframes", "keyframe", k, keyframes[k].timestamp_s, keyframes[k].X_MC);
  io::write_file_atomically(path, [&](std::ostream& out) {
    out << "# timestamp tx ty tz qx qy qz qw (keyframes, in the map frame; vbic)\n";
    for (const KeyframePose& kf : keyframes) write_pose_line(out, kf.timestamp_s, kf.X_MC);
  });
}

void write_map_ply(const std::filesystem::path& path, const std::vector<MappedPoint>& points, std::string_view frame) {
  if (frame.find_first_of("\r\n") != std::string_view::npos) {
    throw std::invalid_argument("write_map_ply: the frame's name must be one line (it is a PLY comment)");
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].p_M.allFinite() || !points[i].view_direction_M.allFinite()) {
      throw std::invalid_argument("write_map_ply: point " + std::to_string(i) + " is not finite");
    }
  }
  io::write_file_atomically(path, [&](std::ostream& out) {
    out << "ply\nformat ascii 1.0\ncomment vbic feature map, " << frame << ", metres\n"
        << "element vertex " << points.size() << "\n"
        << "property double x\nproperty double y\nproperty double z\nproperty int observations\n"
        << "property float view_x\nproperty float view_y\nproperty float view_z\nend_header\n";
    char line[256];
    for (const MappedPoint& p : points) {
      std::snprintf(line, sizeof line, "%.7f %.7f %.7f %d %.5f %.5f %.5f\n", p.p_M.x(), p.p_M.y(), p.p_M.z(),
                    p.observations, p.view_direction_M.x(), p.view_direction_M.y(), p.view_direction_M.z());
      out << line;
    }
  });
}

}  // namespace vbic::perception
