#include "vbic/io/point_cloud_io.hpp"

#include "cloud_readers.hpp"
#include "vbic/io/atomic_file.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
#include <utility>
#include <stdexcept>
#include <string>

namespace vbic::io {
namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw std::runtime_error("point cloud '" + path.string() + "': " + what);
}

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace

PointCloudFile read_point_cloud_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail(path, "no such file");
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "not a regular file");
  const std::string ext = lower_extension(path);
  if (ext != ".ply" && ext != ".pcd" && ext != ".xyz" && ext != ".txt") {
    fail(path, "unknown extension '" + ext + "'; expected .ply, .pcd, .xyz or .txt");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open for reading");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) fail(path, "read error");
  geometry::PointCloud cloud;
  try {
    if (ext == ".ply") cloud = detail::parse_ply(bytes);
    else if (ext == ".pcd") cloud = detail::parse_pcd(bytes);
    else cloud = detail::parse_xyz(bytes);
  } catch (const std::exception& e) {
    fail(path, e.what());
  }
  PointCloudFile out;
  // An organized cloud keeps its pixels without depth as NaN points: left out and counted.
  std::size_t kept = 0;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    if (cloud.points[i].array().isNaN().all()) {
      ++out.missing_points;
      continue;
    }
    if (kept != i) cloud.points[kept] = cloud.points[i];
    ++kept;
  }
  const std::size_t read = cloud.points.size();
  cloud.points.resize(kept);
  if (cloud.empty()) fail(path, read == 0 ? "holds no points" : "holds no points with a position (all " + std::to_string(read) + " are NaN)");
  // The bounds every entry point that takes a cloud checks (geometry::validate_point_cloud),
  // here with the file's name: a 1e308 read from a corrupt file is no position.
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3d& p = cloud.points[i];
    if (!p.allFinite()) fail(path, "point " + std::to_string(i) + " has a non-finite coordinate (NaN or inf); expected finite x, y, z");
    if (p.cwiseAbs().maxCoeff() > geometry::kMaxCoordinate_m) {
      std::ostringstream text;
      text << "point " << i << " (" << p.x() << ", " << p.y() << ", " << p.z()
           << ") is beyond the coordinate bound; expected |x|, |y|, |z| <= " << geometry::kMaxCoordinate_m << " m";
      fail(path, text.str());
    }
  }
  out.cloud = std::move(cloud);
  return out;
}

geometry::PointCloud read_point_cloud(const std::filesystem::path& path) { return read_point_cloud_file(path).cloud; }

void write_point_cloud_ply(const std::filesystem::path& path, const geometry::PointCloud& cloud) {
  // The file holds floats: a double beyond their range has no value there (its conversion is
  // undefined), and read_point_cloud would refuse it anyway. An empty cloud is a valid file.
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3d& p = cloud.points[i];
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > geometry::kMaxCoordinate_m) {
      throw std::invalid_argument("write_point_cloud_ply: '" + path.string() + "': point " + std::to_string(i) +
                                  " is not finite or beyond ±1e6 m (geometry::kMaxCoordinate_m)");
    }
  }
  write_file_atomically(path, [&](std::ostream& out) {
    out << "ply\nformat binary_little_endian 1.0\ncomment written by vbic\nelement vertex " << cloud.size()
        << "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    for (const auto& p : cloud.points) {
      const float v[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
      out.write(reinterpret_cast<const char*>(v), sizeof v);
    }
  }, true);
}

}  // namespace vbic::io
