#include "vbic/io/frame_folder.hpp"

#include "vbic/io/atomic_file.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <ostream>
#include <stdexcept>

namespace vbic::io {
namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

std::string frame_file_name(int k) {
  if (k < 0) throw std::invalid_argument("frame_file_name: expected a frame index >= 0, got " + std::to_string(k));
  char name[32];
  std::snprintf(name, sizeof name, "%06d.png", k);
  return name;
}

void write_camera_yaml(const std::filesystem::path& path, const FrameFolderCamera& c) {
  c.intrinsics.validate();
  if (!(std::isfinite(c.baseline_m) && c.baseline_m >= 0)) {
    throw std::invalid_argument("write_camera_yaml: baseline_m must be finite and >= 0, got " + number(c.baseline_m));
  }
  if (!(std::isfinite(c.depth_scale) && c.depth_scale > 0)) {
    throw std::invalid_argument("write_camera_yaml: depth_scale must be finite and > 0, got " + number(c.depth_scale));
  }
  if (c.mode != "mono" && c.mode != "stereo" && c.mode != "rgbd") {
    throw std::invalid_argument("write_camera_yaml: mode must be mono, stereo or rgbd, got '" + c.mode + "'");
  }
  const geometry::PinholeIntrinsics& K = c.intrinsics;
  write_file_atomically(path, [&](std::ostream& out) {
    out << "# pinhole camera of the colour (left) images; pixel centres at integers,\n"
           "# rows top first, x right, y down, z forward (OpenCV convention)\n"
        << "mode: " << c.mode << '\n'
        << "width: " << K.width << '\n'
        << "height: " << K.height << '\n'
        << "fx: " << number(K.fx) << '\n'
        << "fy: " << number(K.fy) << '\n'
        << "cx: " << number(K.cx) << '\n'
        << "cy: " << number(K.cy) << '\n'
        << "baseline: " << number(c.baseline_m) << "   # metres, right camera at +x of the left; 0 without a pair\n"
        << "depth_scale: " << number(c.depth_scale) << "   # depth PNG value per metre; a 0 pixel has no depth\n";
  });
}

void write_tum_poses(const std::filesystem::path& path, const std::vector<double>& t_s,
                     const std::vector<geometry::Posed>& X_WC) {
  if (t_s.size() != X_WC.size()) {
    throw std::invalid_argument("write_tum_poses: " + std::to_string(t_s.size()) + " times for " +
                                std::to_string(X_WC.size()) + " poses");
  }
  // What the readers would reject (or misread as another rotation): say which line it would be.
  for (std::size_t k = 0; k < t_s.size(); ++k) {
    if (!std::isfinite(t_s[k])) {
      throw std::invalid_argument("write_tum_poses: time " + std::to_string(k) + " is not finite");
    }
    if (!X_WC[k].matrix().allFinite() || !geometry::is_rotation(Eigen::Matrix3d(X_WC[k].linear()), 1e-6)) {
      throw std::invalid_argument("write_tum_poses: pose " + std::to_string(k) +
                                  " is not a finite rigid motion (rotation orthonormal to 1e-6)");
    }
  }
  write_file_atomically(path, [&](std::ostream& out) {
    out << "# timestamp tx ty tz qx qy qz qw: X_WC of the colour (left) camera, metres, TUM RGB-D format\n";
    for (std::size_t k = 0; k < t_s.size(); ++k) {
      const Eigen::Quaterniond q(X_WC[k].linear());
      const Eigen::Vector3d& p = X_WC[k].translation();
      out << number(t_s[k]) << ' ' << number(p.x()) << ' ' << number(p.y()) << ' ' << number(p.z()) << ' '
          << number(q.x()) << ' ' << number(q.y()) << ' ' << number(q.z()) << ' ' << number(q.w()) << '\n';
    }
  });
}

}  // namespace vbic::io
