// map_accuracy: the error of a `vbic map` map against the scene it was rendered from.
//
//   map_accuracy MAP.ply POSES.txt SCENE.yaml
//
// MAP.ply is in the map frame M, the first camera's; POSES.txt (TUM, the true X_WC of each
// frame, as render_scan writes it) gives that camera's true pose, which places the map in W.
// Prints `map_median_mm <m> within_1cm_pct <p> points <n>`: the median distance of the map's
// points to the scene's meshes (the nearest of them; scenario::MeshGroundTruth), and the share
// within 1 cm, as docs/benchmarks.md measures a map.
#include "vbic/io/point_cloud_io.hpp"
#include "vbic/io/scene_file.hpp"
#include "vbic/io/triangle_mesh.hpp"
#include "vbic/scenario/mesh_ground_truth.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: map_accuracy MAP.ply POSES.txt SCENE.yaml\n");
    return 2;
  }
  try {
    const vbic::geometry::PointCloud map_M = vbic::io::read_point_cloud(argv[1]);
    std::ifstream poses(argv[2]);
    std::string line;
    vbic::geometry::Posed X_WC0 = vbic::geometry::Posed::Identity();
    bool found = false;
    while (!found && std::getline(poses, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream in(line);
      double t, x, y, z, qx, qy, qz, qw;
      if (!(in >> t >> x >> y >> z >> qx >> qy >> qz >> qw)) throw std::runtime_error(std::string(argv[2]) + ": expected 't tx ty tz qx qy qz qw'");
      X_WC0.linear() = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
      X_WC0.translation() = Eigen::Vector3d(x, y, z);
      found = true;
    }
    if (!found) throw std::runtime_error(std::string(argv[2]) + ": no pose");
    const vbic::io::SceneDescription scene = vbic::io::load_scene_file(argv[3]);
    std::vector<vbic::scenario::MeshGroundTruth> truths;
    for (const vbic::io::SceneTarget& t : scene.targets) truths.emplace_back(vbic::io::load_mesh(t.mesh), t.X_WT);
    std::vector<Eigen::Vector3d> p_W;
    for (const Eigen::Vector3d& p : map_M.points) p_W.push_back(X_WC0 * p);
    std::vector<double> d(p_W.size(), std::numeric_limits<double>::infinity());
    for (const vbic::scenario::MeshGroundTruth& truth : truths) {
      const std::vector<vbic::scenario::ClosestPoint> c = truth.closest(p_W, 2);
      for (std::size_t i = 0; i < d.size(); ++i) d[i] = std::min(d[i], c[i].distance_m);
    }
    if (d.empty()) throw std::runtime_error(std::string(argv[1]) + ": no points");
    const std::size_t within = static_cast<std::size_t>(std::count_if(d.begin(), d.end(), [](double v) { return v <= 0.01; }));
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    std::printf("map_median_mm %.3f within_1cm_pct %.1f points %zu\n", 1000.0 * d[d.size() / 2],
                100.0 * static_cast<double>(within) / static_cast<double>(d.size()), d.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "map_accuracy: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
