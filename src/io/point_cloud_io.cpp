#include "vbic/io/point_cloud_io.hpp"

#include "vbic/io/atomic_file.hpp"

#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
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

// Parses one number at `p`, skipping leading blanks and one separator comma.
bool parse_number(const char*& p, const char* end, double& v) {
  while (p < end && (*p == ' ' || *p == '\t' || *p == ',' || *p == '\r')) ++p;
  if (p >= end) return false;
  if (*p == '+') ++p;  // from_chars does not take a leading '+'
  const auto r = std::from_chars(p, end, v);
  if (r.ec != std::errc()) return false;
  p = r.ptr;
  return true;
}

geometry::PointCloud read_xyz(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open for reading");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  geometry::PointCloud cloud;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    ++line_no;
    const char* p = text.data() + pos;
    const char* end = text.data() + eol;
    pos = eol + 1;
    const char* q = p;
    while (q < end && std::isspace(static_cast<unsigned char>(*q))) ++q;
    if (q == end || *q == '#') continue;
    double x, y, z;
    if (!parse_number(p, end, x) || !parse_number(p, end, y) || !parse_number(p, end, z)) {
      fail(path, "line " + std::to_string(line_no) + ": expected three numbers 'x y z', got '" +
                     std::string(q, static_cast<std::size_t>(std::min<std::ptrdiff_t>(end - q, 60))) + "'");
    }
    cloud.points.emplace_back(x, y, z);
  }
  return cloud;
}

template <class Load>
geometry::PointCloud read_with_pcl(const std::filesystem::path& path, Load load) {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // errors are ours to report
  pcl::PointCloud<pcl::PointXYZ> pc;
  if (load(path.string(), pc) < 0) fail(path, "not a readable file of this format (malformed header or data)");
  geometry::PointCloud cloud;
  cloud.points.reserve(pc.size());
  for (const auto& p : pc.points) cloud.points.emplace_back(p.x, p.y, p.z);
  return cloud;
}

}  // namespace

geometry::PointCloud read_point_cloud(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail(path, "no such file");
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "not a regular file");
  const std::string ext = lower_extension(path);
  geometry::PointCloud cloud;
  if (ext == ".ply") {
    cloud = read_with_pcl(path, [](const std::string& f, pcl::PointCloud<pcl::PointXYZ>& pc) {
      return pcl::io::loadPLYFile(f, pc);
    });
  } else if (ext == ".pcd") {
    cloud = read_with_pcl(path, [](const std::string& f, pcl::PointCloud<pcl::PointXYZ>& pc) {
      return pcl::io::loadPCDFile(f, pc);
    });
  } else if (ext == ".xyz" || ext == ".txt") {
    cloud = read_xyz(path);
  } else {
    fail(path, "unknown extension '" + ext + "'; expected .ply, .pcd, .xyz or .txt");
  }
  if (cloud.empty()) fail(path, "holds no points");
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    if (!cloud.points[i].allFinite()) fail(path, "point " + std::to_string(i) + " has a non-finite coordinate");
  }
  return cloud;
}

void write_point_cloud_ply(const std::filesystem::path& path, const geometry::PointCloud& cloud) {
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
