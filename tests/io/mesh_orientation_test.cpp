#include "vbic/io/mesh_orientation.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

namespace vbic::io {
namespace {

namespace fs = std::filesystem;

// The unit cube, 12 triangles counter-clockwise seen from outside.
TriangleMesh cube() {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.positions.emplace_back(float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1));
  const int quads[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
  const Eigen::Vector3f centre = Eigen::Vector3f::Constant(0.5f);
  for (const auto& q : quads) {
    for (const Eigen::Vector3i& t : {Eigen::Vector3i(q[0], q[1], q[2]), Eigen::Vector3i(q[0], q[2], q[3])}) {
      const Eigen::Vector3f a = m.positions[t[0]], b = m.positions[t[1]], c = m.positions[t[2]];
      const bool outwards = (b - a).cross(c - a).dot((a + b + c) / 3 - centre) > 0;
      m.triangles.push_back(outwards ? t : Eigen::Vector3i(t[0], t[2], t[1]));
    }
  }
  for (const Eigen::Vector3f& p : m.positions) m.normals.push_back((p - centre).normalized());
  return m;
}

// A 4 x 3 panel in z = 0 facing +z, normals +z; `reversed` winds it facing −z, normals kept.
TriangleMesh panel(bool reversed, bool with_normals = true) {
  TriangleMesh m;
  for (int j = 0; j <= 3; ++j) {
    for (int i = 0; i <= 4; ++i) m.positions.emplace_back(0.1f * float(i), 0.1f * float(j), 0.f);
  }
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 4; ++i) {
      const int a = j * 5 + i, b = a + 1, c = a + 6, d = a + 5;
      m.triangles.emplace_back(a, b, c);
      m.triangles.emplace_back(a, c, d);
    }
  }
  if (reversed) {
    for (Eigen::Vector3i& t : m.triangles) std::swap(t[1], t[2]);
  }
  if (with_normals) m.normals.assign(m.positions.size(), Eigen::Vector3f::UnitZ());
  return m;
}

Eigen::Vector3f face_normal(const TriangleMesh& m, std::size_t t) {
  const Eigen::Vector3i& f = m.triangles[t];
  return (m.positions[f[1]] - m.positions[f[0]]).cross(m.positions[f[2]] - m.positions[f[0]]).normalized();
}

TEST(MeshOrientation, AConsistentOutwardCubeIsLeftAsItIs) {
  TriangleMesh m = cube();
  const TriangleMesh before = m;
  const MeshOrientation o = orient_consistently(m);
  EXPECT_TRUE(o.closed());
  EXPECT_EQ(o.components, 1);
  EXPECT_EQ(o.boundary_edges, 0);
  EXPECT_FALSE(o.changes());
  EXPECT_EQ(o.summary(m.triangles.size()), "");
  EXPECT_EQ(m.triangles, before.triangles);
}

TEST(MeshOrientation, ACubeWithOneFlippedFaceIsMadeConsistent) {
  for (std::size_t flipped = 0; flipped < 12; ++flipped) {  // the first triangle too: the pass starts there
    TriangleMesh m = cube();
    const TriangleMesh truth = m;
    std::swap(m.triangles[flipped][1], m.triangles[flipped][2]);
    const MeshOrientation o = orient_consistently(m);
    EXPECT_EQ(o.flipped_triangles, 1) << flipped;
    EXPECT_EQ(o.reversed_components, 0);
    EXPECT_EQ(m.triangles, truth.triangles) << flipped;
    EXPECT_NE(o.summary(m.triangles.size()).find("1 of 12 triangles turned"), std::string::npos);
  }
}

TEST(MeshOrientation, AnInsideOutCubeIsTurnedOutwardsAndItsInwardNormalsToo) {
  TriangleMesh m = cube();
  const TriangleMesh truth = m;
  for (Eigen::Vector3i& t : m.triangles) std::swap(t[1], t[2]);
  const MeshOrientation o = orient_consistently(m);
  EXPECT_EQ(o.flipped_triangles, 12);
  EXPECT_EQ(o.reversed_components, 1);
  EXPECT_EQ(m.triangles, truth.triangles);
  EXPECT_EQ(m.normals, truth.normals);  // they pointed outwards already

  // Inside out with inward normals (a consistent but inverted solid): both turn.
  TriangleMesh inward = cube();
  for (Eigen::Vector3i& t : inward.triangles) std::swap(t[1], t[2]);
  for (Eigen::Vector3f& n : inward.normals) n = -n;
  const MeshOrientation oi = orient_consistently(inward);
  EXPECT_EQ(inward.triangles, truth.triangles);
  EXPECT_EQ(inward.normals, truth.normals);
  EXPECT_NE(oi.summary(12).find("8 vertex normals turned outwards"), std::string::npos);
}

TEST(MeshOrientation, AnOpenPanelFollowsItsVertexNormals) {
  TriangleMesh twin = panel(true);
  const MeshOrientation o = orient_consistently(twin);
  EXPECT_FALSE(o.closed());
  EXPECT_EQ(o.flipped_triangles, 24);
  EXPECT_EQ(twin.triangles, panel(false).triangles);
  for (std::size_t t = 0; t < twin.triangles.size(); ++t) EXPECT_GT(face_normal(twin, t).z(), 0.99f);

  // Without normals there is nothing to say which side is out: a panel keeps its winding, a
  // mixed one takes the majority's.
  TriangleMesh bare = panel(true, false);
  EXPECT_FALSE(orient_consistently(bare).changes());
  TriangleMesh mixed = panel(false, false);
  std::swap(mixed.triangles[5][1], mixed.triangles[5][2]);
  std::swap(mixed.triangles[17][1], mixed.triangles[17][2]);
  EXPECT_EQ(orient_consistently(mixed).flipped_triangles, 2);
  EXPECT_EQ(mixed.triangles, panel(false, false).triangles);
}

TEST(MeshOrientation, SeamVerticesAreWeldedAndSeparatePartsOrientedEachOnItsOwn) {
  // Two cubes, one inside out, and the second's vertices duplicated per triangle (as uv seams do).
  TriangleMesh m = cube();
  TriangleMesh second = cube();
  for (const Eigen::Vector3i& t : second.triangles) {
    const int base = static_cast<int>(m.positions.size());
    for (int k = 0; k < 3; ++k) {
      m.positions.push_back(second.positions[t[k]] + Eigen::Vector3f(3, 0, 0));
      m.normals.push_back(second.normals[t[k]]);
    }
    m.triangles.emplace_back(base, base + 2, base + 1);  // inside out
  }
  const MeshOrientation o = orient_consistently(m);
  EXPECT_EQ(o.components, 2);
  EXPECT_EQ(o.closed_components, 2);
  EXPECT_EQ(o.flipped_triangles, 12);
  for (std::size_t t = 12; t < 24; ++t) {
    const Eigen::Vector3i& f = m.triangles[t];
    const Eigen::Vector3f c = (m.positions[f[0]] + m.positions[f[1]] + m.positions[f[2]]) / 3;
    EXPECT_GT(face_normal(m, t).dot(c - Eigen::Vector3f(3.5f, 0.5f, 0.5f)), 0) << t;
  }
}

TEST(MeshOrientation, AMoebiusStripAndANonManifoldEdgeAreRefused) {
  TriangleMesh strip;
  constexpr int kN = 24;
  for (int i = 0; i < kN; ++i) {
    const double th = 2 * std::numbers::pi * i / kN;
    for (const double w : {0.2, -0.2}) {
      const double r = 1 + w * std::cos(th / 2);
      strip.positions.emplace_back(float(r * std::cos(th)), float(r * std::sin(th)), float(w * std::sin(th / 2)));
    }
  }
  for (int i = 0; i < kN; ++i) {
    const int a = 2 * i, b = 2 * i + 1;
    // The half twist: the last quad joins the first one's two vertices the other way round.
    const int c = i + 1 < kN ? 2 * i + 2 : 1, d = i + 1 < kN ? 2 * i + 3 : 0;
    strip.triangles.emplace_back(a, b, d);
    strip.triangles.emplace_back(a, d, c);
  }
  const MeshOrientation o = analyse_orientation(strip);
  EXPECT_FALSE(o.orientable());
  EXPECT_NE(o.problem.find("not orientable"), std::string::npos) << o.problem;
  try {
    orient_consistently(strip);
    ADD_FAILURE() << "a Möbius strip was oriented";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cannot be oriented consistently"), std::string::npos) << e.what();
  }

  // A book of three pages on one spine.
  TriangleMesh book;
  book.positions = {{0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}};
  book.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  const MeshOrientation ob = analyse_orientation(book);
  EXPECT_EQ(ob.non_manifold_edges, 1);
  EXPECT_NE(ob.problem.find("non-manifold"), std::string::npos) << ob.problem;
  EXPECT_THROW(orient_consistently(book), std::invalid_argument);
}

TEST(MeshOrientation, LoadMeshTurnsAReversedPanelAndNamesTheFileItRefuses) {
  const fs::path dir = fs::temp_directory_path() / "vbic_mesh_orientation_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // The panel wound away from its normals, as exported.
  std::ostringstream obj;
  const TriangleMesh twin = panel(true);
  for (const Eigen::Vector3f& p : twin.positions) obj << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  obj << "vn 0 0 1\n";
  for (const Eigen::Vector3i& t : twin.triangles) {
    obj << "f " << t[0] + 1 << "//1 " << t[1] + 1 << "//1 " << t[2] + 1 << "//1\n";
  }
  std::ofstream(dir / "twin.obj") << obj.str();
  std::stringstream log;
  std::streambuf* old = std::clog.rdbuf(log.rdbuf());
  const TriangleMesh loaded = load_mesh(dir / "twin.obj");
  std::clog.rdbuf(old);
  EXPECT_NE(log.str().find("twin.obj"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("24 of 24 triangles turned"), std::string::npos) << log.str();
  for (std::size_t t = 0; t < loaded.triangles.size(); ++t) EXPECT_GT(face_normal(loaded, t).z(), 0.99f);

  std::ofstream(dir / "book.obj") << "v 0 0 0\nv 0 0 1\nv 1 0 0\nv 0 1 0\nv -1 0 0\nf 1 2 3\nf 2 1 4\nf 1 2 5\n";
  try {
    (void)load_mesh(dir / "book.obj");
    ADD_FAILURE() << "a non-manifold mesh was loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("book.obj"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("non-manifold"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(MeshOrientation, RejectsEmptyNonFiniteAndHugeInputs) {
  TriangleMesh empty;
  TriangleMesh not_finite = cube();
  not_finite.positions[3].x() = std::nanf("");
  TriangleMesh huge = cube();
  huge.positions[3].x() = 1e7f;
  testing::expect_all_rejected({
      {"empty", [&] { (void)analyse_orientation(empty); }, "degenerate"},
      {"NaN position", [&] { (void)analyse_orientation(not_finite); }, "position 3"},
      {"huge position", [&] { (void)orient_consistently(huge); }, "position 3"},
  });
}

}  // namespace
}  // namespace vbic::io
