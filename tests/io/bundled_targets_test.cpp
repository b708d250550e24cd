// The bundled data/targets meshes and data/scenes files (made by tools/make_targets): each must
// load, sample its documented analytic surface (data/targets/README.md), face outwards, have the
// expected topology, and carry a texture at ~1000 px/m. Runs from the repository root.
#include "vbic/io/scene_file.hpp"
#include "vbic/io/triangle_mesh.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <numeric>

namespace vbic::io {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;

// The analytic surface as a signed function F (F = 0 on it, > 0 outside), scaled so that |F| is
// the distance to first order, with its bounds.
struct Truth {
  std::string name;
  std::function<double(const Vector3d&)> F;
  std::function<bool(const Vector3d&)> in_bounds;
  int boundary_loops;  // open sheet: 1, tube: 2
};

double naca0018(double x) {
  return 5 * 0.18 * (0.2969 * std::sqrt(x) - 0.1260 * x - 0.3516 * x * x + 0.2843 * x * x * x - 0.1036 * x * x * x * x);
}
double freeform_h(double x, double y) {
  return 0.12 * x * x + 0.08 * y * y + 0.025 * std::sin(2 * kPi * (0.8 * x + 0.3)) * std::cos(2 * kPi * 0.6 * y);
}
// The blade section at height z: chord fraction x (0 leading, 1 trailing edge) and local y.
Eigen::Vector2d blade_section(const Vector3d& p) {
  const double chord = 0.6 - 0.2 * p.z() / 1.2, twist = -10.0 * kPi / 180 * p.z() / 1.2;
  const Eigen::Vector2d local = Eigen::Rotation2Dd(-twist) * Eigen::Vector2d(p.x(), p.y());
  return {std::max(0.0, local.x() / chord + 0.25), local.y() / chord};
}
double blade_F(const Vector3d& p) {  // (|y_local| − t(x)) · chord
  const Eigen::Vector2d s = blade_section(p);
  return (std::abs(s.y()) - naca0018(s.x())) * (0.6 - 0.2 * p.z() / 1.2);
}
Vector3d gradient(const std::function<double(const Vector3d&)>& F, const Vector3d& p) {
  const double h = 1e-6;
  Vector3d g;
  for (int k = 0; k < 3; ++k) g[k] = (F(p + h * Vector3d::Unit(k)) - F(p - h * Vector3d::Unit(k))) / (2 * h);
  return g;
}

std::vector<Truth> truths() {
  const double e = 1e-5;
  auto board = [e](const std::string& n) {
    return Truth{n, [](const Vector3d& p) { return p.z(); },
                 [e](const Vector3d& p) { return std::abs(p.x()) <= 0.5 + e && std::abs(p.y()) <= 0.4 + e; }, 1};
  };
  return {board("board"), board("board_featureless"),
          {"half_cylinder", [](const Vector3d& p) { return std::hypot(p.x(), p.z()) - 0.3; },
           [e](const Vector3d& p) { return p.z() >= -e && std::abs(p.y()) <= 0.4 + e; }, 1},
          {"pipe", [](const Vector3d& p) { return std::hypot(p.x(), p.y()) - 0.15; },
           [e](const Vector3d& p) { return std::abs(p.z()) <= 0.6 + e; }, 2},
          {"dome", [](const Vector3d& p) { return (p - Vector3d(0, 0, -0.25)).norm() - 0.5; },
           [e](const Vector3d& p) { return p.z() >= -e; }, 1},
          {"blade", [](const Vector3d& p) { return blade_F(p) / gradient(blade_F, p).norm(); },
           [e](const Vector3d& p) { return p.z() >= -e && p.z() <= 1.2 + e; }, 2},
          {"freeform",
           [](const Vector3d& p) {
             const double d = 1e-6, hx = (freeform_h(p.x() + d, p.y()) - freeform_h(p.x() - d, p.y())) / (2 * d),
                          hy = (freeform_h(p.x(), p.y() + d) - freeform_h(p.x(), p.y() - d)) / (2 * d);
             return (p.z() - freeform_h(p.x(), p.y())) / std::sqrt(1 + hx * hx + hy * hy);
           },
           [e](const Vector3d& p) { return std::abs(p.x()) <= 0.5 + e && std::abs(p.y()) <= 0.5 + e; }, 1}};
}

fs::path mesh_path(const std::string& name) { return fs::path("data/targets") / name / (name + ".obj"); }

// Boundary loops after welding coincident positions (uv seams split vertices); also checks that
// the surface is an oriented manifold: an edge has at most two faces, traversed in opposite directions.
int boundary_loops(const TriangleMesh& m) {
  std::map<std::array<long, 3>, int> weld;
  std::vector<int> id(m.positions.size());
  for (std::size_t i = 0; i < m.positions.size(); ++i) {
    const Eigen::Vector3f& p = m.positions[i];
    const std::array<long, 3> k{std::lround(p.x() * 1e5), std::lround(p.y() * 1e5), std::lround(p.z() * 1e5)};
    id[i] = weld.emplace(k, static_cast<int>(weld.size())).first->second;
  }
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : m.triangles) {
    for (int k = 0; k < 3; ++k) ++directed[{id[t[k]], id[t[(k + 1) % 3]]}];
  }
  std::vector<int> parent(weld.size());
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> root = [&](int a) { return parent[a] == a ? a : parent[a] = root(parent[a]); };
  std::map<int, bool> on_boundary;
  for (const auto& [edge, count] : directed) {
    EXPECT_EQ(count, 1) << "edge used twice in one direction: inconsistent winding or non-manifold";
    if (directed.count({edge.second, edge.first})) continue;
    parent[root(edge.first)] = root(edge.second);
    on_boundary[edge.first] = on_boundary[edge.second] = true;
  }
  std::map<int, bool> roots;
  for (const auto& [v, yes] : on_boundary) roots[root(v)] = yes;
  return static_cast<int>(roots.size());
}

TEST(BundledTargets, SampleTheirAnalyticSurfacesFacingOutwards) {
  for (const Truth& truth : truths()) {
    SCOPED_TRACE(truth.name);
    const TriangleMesh m = load_mesh(mesh_path(truth.name));
    EXPECT_GE(m.triangles.size(), 19000u);
    EXPECT_LE(m.triangles.size(), 100000u);
    ASSERT_EQ(m.uvs.size(), m.positions.size());
    ASSERT_EQ(m.normals.size(), m.positions.size());
    ASSERT_FALSE(m.texture.empty());
    double worst_m = 0, worst_normal = 1;
    Vector3d worst_normal_at = Vector3d::Zero();
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
      const Vector3d p = m.positions[i].cast<double>();
      EXPECT_TRUE(truth.in_bounds(p)) << p.transpose();
      worst_m = std::max(worst_m, std::abs(truth.F(p)));
      // The outward normal is grad F (the blade's F is a ratio of differences: differentiate the
      // raw one). Skipped on the blade's sharp trailing edge, where it is two-valued, and within 1 %
      // of chord of the leading edge, where differences of the √x thickness are unreliable.
      if (truth.name == "blade" && (blade_section(p).x() > 0.999 || blade_section(p).x() < 0.01)) continue;
      const Vector3d grad = truth.name == "blade" ? gradient(blade_F, p) : gradient(truth.F, p);
      const double agreement = grad.normalized().dot(m.normals[i].cast<double>());
      if (agreement < worst_normal) worst_normal = agreement, worst_normal_at = p;
    }
    EXPECT_LT(worst_m, 2e-5) << "vertices lie on the surface (1 µm rounding in the file)";
    EXPECT_GT(worst_normal, 0.999) << "normals are the outward analytic ones; worst at " << worst_normal_at.transpose();
    EXPECT_EQ(boundary_loops(m), truth.boundary_loops);

    // Faces wind counter-clockwise seen from outside; the texture density is uniform.
    double min_px_per_m = 1e9, max_px_per_m = 0;
    const double texels = static_cast<double>(m.texture.width) * m.texture.height;
    for (const auto& t : m.triangles) {
      const Eigen::Vector3f face = (m.positions[t[1]] - m.positions[t[0]]).cross(m.positions[t[2]] - m.positions[t[0]]);
      EXPECT_GT(face.dot(m.normals[t[0]] + m.normals[t[1]] + m.normals[t[2]]), 0.0f);
      const Eigen::Vector2f a = m.uvs[t[1]] - m.uvs[t[0]], b = m.uvs[t[2]] - m.uvs[t[0]];
      const double px_per_m = std::sqrt(std::abs(a.x() * b.y() - a.y() * b.x()) * texels / face.norm());
      min_px_per_m = std::min(min_px_per_m, px_per_m);
      max_px_per_m = std::max(max_px_per_m, px_per_m);
    }
    EXPECT_GT(min_px_per_m, 950.0);
    EXPECT_LT(max_px_per_m, 1250.0);
  }
}

// Mean absolute difference of neighbouring pixels' luminance (0..255): texture at the finest scale.
double fine_contrast(const RgbImage& im) {
  double sum = 0;
  for (int v = 0; v < im.height; ++v) {
    for (int u = 0; u + 1 < im.width; ++u) {
      const std::uint8_t *a = im.pixel(u, v), *b = im.pixel(u + 1, v);
      sum += std::abs((a[0] + a[1] + a[2]) - (b[0] + b[1] + b[2])) / 3.0;
    }
  }
  return sum / (static_cast<double>(im.width - 1) * im.height);
}

TEST(BundledTargets, TexturesAreRichExceptTheFeaturelessBoard) {
  for (const Truth& truth : truths()) {
    const double contrast = fine_contrast(load_mesh(mesh_path(truth.name)).texture);
    if (truth.name == "board_featureless") {
      EXPECT_LT(contrast, 1.0) << truth.name;
    } else {
      EXPECT_GT(contrast, 8.0) << truth.name;
    }
  }
}

TEST(BundledScenes, LoadAndPlaceTheirTargetAheadOfTheOrigin) {
  for (const Truth& truth : truths()) {
    SCOPED_TRACE(truth.name);
    const SceneDescription s = load_scene_file(fs::path("data/scenes") / (truth.name + ".yaml"));
    ASSERT_EQ(s.targets.size(), 1u);
    EXPECT_TRUE(fs::equivalent(s.targets[0].mesh, mesh_path(truth.name)));
    const TriangleMesh m = load_mesh(s.targets[0].mesh);
    double min_x = 1e9, min_z = 1e9;
    for (const auto& p_T : m.positions) {
      const Vector3d p_W = s.targets[0].X_WT * p_T.cast<double>();
      min_x = std::min(min_x, p_W.x());
      min_z = std::min(min_z, p_W.z());
    }
    EXPECT_GT(min_x, 1.1) << "the nearest surface is about 1.5 m ahead";
    EXPECT_LT(min_x, 1.6);
    EXPECT_GE(min_z, -1e-5) << "nothing below the ground";
    if (truth.name.rfind("board", 0) == 0) {
      EXPECT_NEAR(min_z, 0.0, 1e-5) << "the board stands on the ground";
    }
  }
}

}  // namespace
}  // namespace vbic::io
