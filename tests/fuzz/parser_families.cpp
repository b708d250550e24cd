// The fuzzed inputs and their entry points (see parser_families.hpp).
#include "parser_families.hpp"

#include "vbic/geometry/point_cloud.hpp"
#include "vbic/io/calibration.hpp"
#include "vbic/io/image.hpp"
#include "vbic/io/image_sequence.hpp"
#include "vbic/io/point_cloud_io.hpp"
#include "vbic/scenario/scenario_file.hpp"
#include "vbic/io/scene_file.hpp"
#include "vbic/io/triangle_mesh.hpp"
#include "vbic/planning/curve_sampling.hpp"
#include "vbic/planning/curve_spec.hpp"
#include "vbic/planning/directed_projection.hpp"

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace vbic::fuzz {
namespace fs = std::filesystem;
namespace {

void touch(const fs::path& path) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << "";
}

// What `vbic project` does with a cloud after reading it: index it along +x and project from
// in front of it, so that clouds the reader accepts go on through the planner (issue 14's
// crashes were there: a tiny cloud's noise estimate, a NaN cast to a grid index).
void read_and_project_cloud(const fs::path& path) {
  const geometry::PointCloud cloud = io::read_point_cloud(path);
  const Eigen::Vector3d direction(1, 0, 0);
  const planning::DirectedProjector projector(cloud, direction, planning::ProjectionParams{});
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : cloud.points) centre += p / static_cast<double>(cloud.points.size());
  for (const Eigen::Vector3d& start : {Eigen::Vector3d(centre - direction), Eigen::Vector3d(cloud.points.front() - direction),
                                       Eigen::Vector3d(0, 0, 1)}) {
    if (start.allFinite()) (void)projector.project(start);  // vbic project refuses non-finite starts itself
  }
}

// What `vbic project --curve polyline:FILE` does: read, build the curve, sample it both ways.
void read_and_sample_polyline(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::vector<Eigen::Vector2d> points = planning::parse_polyline_csv(in, path.string());
  const auto curve = planning::make_curve(planning::parse_curve_spec("polyline:" + path.string()), points);
  (void)planning::sample_by_count(*curve, 25);
  (void)planning::sample_by_spacing(*curve, 0.005);
}

// The images a sequence list names must exist (only the lists are read, so empty files do).
void prepare_tum(const fs::path& work) {
  std::ostringstream depth;
  for (int k = 0; k < 6; ++k) {
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "%.6f", 1305031102.175304 + 0.033 * k);
    touch(work / "rgb" / (std::string(stamp) + ".png"));
    touch(work / "depth" / (std::string(stamp) + ".png"));
    depth << stamp << " depth/" << stamp << ".png\n";
  }
  std::ofstream(work / "depth.txt") << "# depth maps\n" << depth.str();
}

void prepare_euroc(const fs::path& work) {
  std::ostringstream list;
  list << "#timestamp [ns],filename\n";
  for (int k = 0; k < 6; ++k) {
    const std::string ns = std::to_string(1403636579763555584ll + 50000000ll * k);
    touch(work / "mav0" / "cam0" / "data" / (ns + ".png"));
    touch(work / "mav0" / "cam1" / "data" / (ns + ".png"));
    list << ns << ',' << ns << ".png\n";
  }
  std::ofstream(work / "mav0" / "cam1" / "data.csv") << list.str();
}

void prepare_vbic_sequence(const fs::path& work) {
  for (int k = 0; k < 6; ++k) {
    char name[16];
    std::snprintf(name, sizeof name, "%06d.png", k);
    touch(work / "colour" / name);
    touch(work / "depth" / name);
  }
}

void nothing(const fs::path&) {}

// PNG: after the 8-byte signature, chunks of length (4, big-endian), type (4), data, CRC-32 of
// type and data (4). Recomputes each CRC while the lengths still fit the file.
std::uint32_t crc32(const unsigned char* data, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= data[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}

void fix_png_crcs(std::string& bytes) {
  auto* b = reinterpret_cast<unsigned char*>(bytes.data());
  std::size_t at = 8;
  while (at + 12 <= bytes.size()) {
    const std::size_t length = (std::size_t{b[at]} << 24) | (std::size_t{b[at + 1]} << 16) | (std::size_t{b[at + 2]} << 8) | b[at + 3];
    if (length > bytes.size() - at - 12) return;
    const std::uint32_t crc = crc32(b + at + 4, length + 4);
    for (int k = 0; k < 4; ++k) b[at + 8 + length + static_cast<std::size_t>(k)] = static_cast<unsigned char>(crc >> (24 - 8 * k));
    at += 12 + length;
  }
}

}  // namespace

std::vector<ParserFamily> parser_families() {
  using io::SequenceFormat;
  return {
      {"ply", "cloud.ply", nothing, read_and_project_cloud, {}},
      {"pcd", "cloud.pcd", nothing, read_and_project_cloud, {}},
      {"xyz", "cloud.xyz", nothing, read_and_project_cloud, {}},
      {"polyline", "curve.csv", nothing, read_and_sample_polyline, {}},
      {"scenario", "scenario.yaml", nothing, [](const fs::path& p) { (void)scenario::load_scenario_file(p); }, {}},
      {"scene", "scene.yaml", nothing, [](const fs::path& p) { (void)io::load_scene_file(p); }, {}},
      {"calibration", "camera.yaml", nothing, [](const fs::path& p) { (void)io::read_calibration({p}); }, {}},
      {"tum", "rgb.txt", prepare_tum,
       [](const fs::path& p) { (void)io::read_image_sequence(p.parent_path(), SequenceFormat::tum_rgbd); }, {}},
      {"euroc", "mav0/cam0/data.csv", prepare_euroc,
       [](const fs::path& p) { (void)io::read_image_sequence(p.parent_path().parent_path().parent_path(), SequenceFormat::euroc); }, {}},
      {"vbic-seq", "poses.txt", prepare_vbic_sequence,
       [](const fs::path& p) { (void)io::read_image_sequence(p.parent_path(), SequenceFormat::vbic); }, {}},
      {"rgb-png", "image.png", nothing, [](const fs::path& p) { (void)io::read_rgb_image(p); }, fix_png_crcs},
      {"depth-png", "depth.png", nothing, [](const fs::path& p) { (void)io::read_depth_png(p); }, fix_png_crcs},
      {"mesh-ply", "mesh.ply", nothing, [](const fs::path& p) { (void)io::load_mesh(p); }, {}},
  };
}

std::string read_case_file(const fs::path& path, const fs::path& data_dir) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("fuzz: cannot read '" + path.string() + "'");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();
  const std::string key = "@DATA@";
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at)) {
    text.replace(at, key.size(), data_dir.string());
    at += data_dir.string().size();
  }
  return text;
}

}  // namespace vbic::fuzz
