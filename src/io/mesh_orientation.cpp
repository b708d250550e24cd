// Orientation of a mesh's faces: a breadth-first pass over the edges two triangles share, then
// each part faced outwards as a whole (signed volume, or the vertex normals of an open part).
#include "vbic/io/mesh_orientation.hpp"

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace vbic::io {

std::vector<int> weld_by_position(const TriangleMesh& mesh) {
  Eigen::Vector3f lo = mesh.positions.front(), hi = lo;
  for (const Eigen::Vector3f& p : mesh.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double cell = std::max(1e-6 * static_cast<double>((hi - lo).norm()), 1e-12);
  using Cell = std::array<std::int64_t, 3>;
  struct CellHash {
    std::size_t operator()(const Cell& c) const {
      std::uint64_t h = 1469598103934665603ull;  // FNV-1a
      for (const std::int64_t x : c) h = (h ^ static_cast<std::uint64_t>(x)) * 1099511628211ull;
      return static_cast<std::size_t>(h);
    }
  };
  std::unordered_map<Cell, int, CellHash> first_in_cell;
  first_in_cell.reserve(mesh.positions.size());
  std::vector<int> weld(mesh.positions.size());
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    Cell c;
    for (int k = 0; k < 3; ++k) {
      c[static_cast<std::size_t>(k)] = std::llround((mesh.positions[i][k] - lo[k]) / cell);
    }
    weld[i] = first_in_cell.try_emplace(c, static_cast<int>(i)).first->second;
  }
  return weld;
}
namespace {


// An undirected edge and the triangles along it, each with the direction it runs the edge in.
struct EdgeUse {
  int count = 0;
  int triangle[2] = {-1, -1};
  bool forward[2] = {false, false};  // runs from the lower welded index to the higher
};

std::uint64_t edge_key(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

}  // namespace

bool MeshOrientation::changes() const {
  if (flipped_triangles > 0) return true;
  for (const bool f : flip_normals) {
    if (f) return true;
  }
  return false;
}

std::string MeshOrientation::summary(std::size_t triangle_count) const {
  if (!changes()) return {};
  long normals = 0;
  for (const bool f : flip_normals) normals += f ? 1 : 0;
  std::string s = std::to_string(flipped_triangles) + " of " + std::to_string(triangle_count) +
                  " triangles turned to wind them consistently";
  if (reversed_components > 0) {
    s += " (" + std::to_string(reversed_components) + " of " + std::to_string(components) +
         " parts turned as a whole: inside out, or wound against their vertex normals)";
  }
  if (normals > 0) s += "; " + std::to_string(normals) + " vertex normals turned outwards";
  return s;
}

MeshOrientation analyse_orientation(const TriangleMesh& mesh) {
  mesh.validate();
  MeshOrientation out;
  const std::size_t n = mesh.triangles.size();
  out.flip.assign(n, false);
  out.flip_normals.assign(mesh.normals.size(), false);
  const std::vector<int> weld = weld_by_position(mesh);
  std::vector<std::array<int, 3>> welded(n);
  std::vector<bool> degenerate(n, false);
  std::unordered_map<std::uint64_t, EdgeUse> edges;
  edges.reserve(3 * n);
  for (std::size_t t = 0; t < n; ++t) {
    const Eigen::Vector3i& f = mesh.triangles[t];
    welded[t] = {weld[static_cast<std::size_t>(f[0])], weld[static_cast<std::size_t>(f[1])],
                 weld[static_cast<std::size_t>(f[2])]};
    const auto& w = welded[t];
    if (w[0] == w[1] || w[1] == w[2] || w[2] == w[0]) {
      degenerate[t] = true;  // welded to a sliver: part of no surface
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const int a = w[static_cast<std::size_t>(k)], b = w[static_cast<std::size_t>((k + 1) % 3)];
      EdgeUse& e = edges[a < b ? edge_key(a, b) : edge_key(b, a)];
      if (e.count < 2) {
        e.triangle[e.count] = static_cast<int>(t);
        e.forward[e.count] = a < b;
      }
      ++e.count;
    }
  }
  std::uint64_t first_non_manifold = 0;
  for (const auto& [key, e] : edges) {
    if (e.count == 1) ++out.boundary_edges;
    if (e.count > 2 && out.non_manifold_edges++ == 0) first_non_manifold = key;
  }
  if (out.non_manifold_edges > 0) {
    out.problem = std::to_string(out.non_manifold_edges) +
                  " edges are shared by three or more triangles (non-manifold; the first joins vertices " +
                  std::to_string(first_non_manifold >> 32) + " and " + std::to_string(first_non_manifold & 0xffffffffu) +
                  "), so no winding can run each edge once each way";
  }

  // Breadth-first over shared edges: a neighbour that runs the shared edge the same way turns.
  std::vector<int> component(n, -1);
  std::deque<int> queue;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (degenerate[seed] || component[seed] >= 0) continue;
    const int id = out.components++;
    std::vector<int> members;
    bool boundary = false;
    component[seed] = id;
    queue.push_back(static_cast<int>(seed));
    while (!queue.empty()) {
      const int t = queue.front();
      queue.pop_front();
      members.push_back(t);
      const auto& w = welded[static_cast<std::size_t>(t)];
      for (int k = 0; k < 3; ++k) {
        const int a = w[static_cast<std::size_t>(k)], b = w[static_cast<std::size_t>((k + 1) % 3)];
        const EdgeUse& e = edges.at(a < b ? edge_key(a, b) : edge_key(b, a));
        if (e.count != 2) {
          boundary = true;
          continue;
        }
        const int side = e.triangle[0] == t ? 0 : 1;
        const int other = e.triangle[1 - side];
        // The neighbour's flip that makes the two run the edge in opposite directions.
        const bool want = (e.forward[0] == e.forward[1]) != out.flip[static_cast<std::size_t>(t)];
        if (component[static_cast<std::size_t>(other)] < 0) {
          component[static_cast<std::size_t>(other)] = id;
          out.flip[static_cast<std::size_t>(other)] = want;
          queue.push_back(other);
        } else if (out.flip[static_cast<std::size_t>(other)] != want && out.problem.empty()) {
          out.problem = "not orientable: triangles " + std::to_string(t) + " and " + std::to_string(other) +
                        " cannot both run their shared edge the other's way round (a Möbius-like part, or a "
                        "surface through itself)";
        }
      }
    }
    // The part as a whole: outwards by volume when closed, else by its normals, else as most were.
    double volume6 = 0, normal_score = 0;
    long turned = 0;
    for (const int t : members) {
      Eigen::Vector3i f = mesh.triangles[static_cast<std::size_t>(t)];
      if (out.flip[static_cast<std::size_t>(t)]) {
        std::swap(f[1], f[2]);
        ++turned;
      }
      const Eigen::Vector3d p0 = mesh.positions[static_cast<std::size_t>(f[0])].cast<double>();
      const Eigen::Vector3d p1 = mesh.positions[static_cast<std::size_t>(f[1])].cast<double>();
      const Eigen::Vector3d p2 = mesh.positions[static_cast<std::size_t>(f[2])].cast<double>();
      volume6 += p0.dot(p1.cross(p2));
      if (!mesh.normals.empty()) {
        const Eigen::Vector3d face = (p1 - p0).cross(p2 - p0);
        for (int k = 0; k < 3; ++k) normal_score += face.dot(mesh.normals[static_cast<std::size_t>(f[k])].cast<double>());
      }
    }
    bool reverse = false;
    if (!boundary) {
      reverse = volume6 < 0;
      ++out.closed_components;
    } else if (normal_score != 0) {
      reverse = normal_score < 0;
    } else {
      reverse = 2 * turned > static_cast<long>(members.size());
    }
    if (reverse) {
      for (const int t : members) out.flip[static_cast<std::size_t>(t)] = !out.flip[static_cast<std::size_t>(t)];
      normal_score = -normal_score;
      turned = static_cast<long>(members.size()) - turned;
    }
    if (2 * turned > static_cast<long>(members.size())) ++out.reversed_components;
    out.flipped_triangles += turned;
    // A closed part now faces outwards; normals that point inwards would shade it from inside.
    if (!boundary && normal_score < 0) {
      for (const int t : members) {
        for (int k = 0; k < 3; ++k) out.flip_normals[static_cast<std::size_t>(mesh.triangles[static_cast<std::size_t>(t)][k])] = true;
      }
    }
  }
  return out;
}

MeshOrientation orient_consistently(TriangleMesh& mesh) {
  MeshOrientation o = analyse_orientation(mesh);
  if (!o.orientable()) throw std::invalid_argument("triangle mesh: cannot be oriented consistently: " + o.problem);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (o.flip[t]) std::swap(mesh.triangles[t][1], mesh.triangles[t][2]);
  }
  for (std::size_t i = 0; i < mesh.normals.size(); ++i) {
    if (o.flip_normals[i]) mesh.normals[i] = -mesh.normals[i];
  }
  return o;
}

}  // namespace vbic::io
