#include "vbic/io/triangle_mesh.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <fstream>
#include <map>
#include <random>
#include <set>

namespace vbic::io {
namespace {

namespace fs = std::filesystem;

class MeshIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vbic_mesh_test_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write_text(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

// A wavy 12 x 8 grid with uvs, analytic normals and a random 16 x 8 texture.
TriangleMesh wavy_patch() {
  TriangleMesh m;
  const int nx = 12, ny = 8;
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const float x = 0.05f * i, y = 0.04f * j, z = 0.01f * std::sin(10.0f * x) * std::cos(7.0f * y);
      m.positions.emplace_back(x, y, z);
      const float zx = 0.1f * std::cos(10.0f * x) * std::cos(7.0f * y), zy = -0.07f * std::sin(10.0f * x) * std::sin(7.0f * y);
      m.normals.push_back(Eigen::Vector3f(-zx, -zy, 1).normalized());
      m.uvs.emplace_back(static_cast<float>(i) / nx, static_cast<float>(j) / ny);
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i;
      m.triangles.emplace_back(a, a + 1, a + nx + 2);
      m.triangles.emplace_back(a, a + nx + 2, a + nx + 1);
    }
  }
  std::mt19937 rng(11);
  m.texture = RgbImage{16, 8, std::vector<std::uint8_t>(16 * 8 * 3)};
  for (auto& b : m.texture.rgb) b = static_cast<std::uint8_t>(rng() & 0xff);
  m.diffuse_rgb = Eigen::Vector3f(0.25f, 0.5f, 0.75f);
  return m;
}

using Key = std::array<float, 3>;
Key key(const Eigen::Vector3f& p) { return {p.x(), p.y(), p.z()}; }

// A triangle as its corner positions, rotated so the smallest comes first (keeps the winding).
std::array<Key, 3> corners(const TriangleMesh& m, const Eigen::Vector3i& t) {
  std::array<Key, 3> c{key(m.positions[t[0]]), key(m.positions[t[1]]), key(m.positions[t[2]])};
  std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
  return c;
}

TEST_F(MeshIo, ObjRoundTripKeepsGeometryUvsWindingAndTexture) {
  const TriangleMesh m = wavy_patch();
  save_mesh_obj(dir_ / "patch.obj", m);
  EXPECT_TRUE(fs::exists(dir_ / "patch.mtl"));
  EXPECT_TRUE(fs::exists(dir_ / "patch.png"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 3) << "temporaries left behind";

  const TriangleMesh r = load_mesh(dir_ / "patch.obj");
  ASSERT_EQ(r.positions.size(), m.positions.size());  // shared corners joined again, none lost
  ASSERT_EQ(r.triangles.size(), m.triangles.size());
  ASSERT_EQ(r.uvs.size(), r.positions.size());
  ASSERT_EQ(r.normals.size(), r.positions.size());
  // assimp may reorder vertices: match them by position (the OBJ text holds floats exactly).
  std::map<Key, int> original;
  for (std::size_t i = 0; i < m.positions.size(); ++i) original[key(m.positions[i])] = static_cast<int>(i);
  for (std::size_t i = 0; i < r.positions.size(); ++i) {
    const auto it = original.find(key(r.positions[i]));
    ASSERT_NE(it, original.end()) << "vertex " << i << " is not an original position";
    EXPECT_LT((r.uvs[i] - m.uvs[it->second]).norm(), 1e-6f) << "uvs keep v up (OBJ convention)";
    EXPECT_LT((r.normals[i] - m.normals[it->second]).norm(), 1e-5f);
  }
  std::set<std::array<Key, 3>> faces;
  for (const auto& t : m.triangles) faces.insert(corners(m, t));
  for (const auto& t : r.triangles) EXPECT_EQ(faces.count(corners(r, t)), 1u) << "a triangle changed or flipped";
  ASSERT_EQ(r.texture.width, 16);
  ASSERT_EQ(r.texture.height, 8);
  EXPECT_EQ(r.texture.rgb, m.texture.rgb);
  EXPECT_LT((r.diffuse_rgb - m.diffuse_rgb).norm(), 1e-6f);
}

TEST_F(MeshIo, LoadsPlyAndStlAndComputesMissingNormals) {
  // A unit square as one quad (triangulated on load) in ASCII PLY, without normals.
  const fs::path ply = write_text("quad.ply",
                                  "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                                  "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                                  "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  const TriangleMesh q = load_mesh(ply);
  EXPECT_EQ(q.positions.size(), 4u);
  ASSERT_EQ(q.triangles.size(), 2u);
  EXPECT_TRUE(q.uvs.empty());
  EXPECT_TRUE(q.texture.empty());
  ASSERT_EQ(q.normals.size(), 4u);
  for (const auto& n : q.normals) EXPECT_LT((n - Eigen::Vector3f::UnitZ()).norm(), 1e-5f) << "CCW quad faces +z";

  // Two facets of a tetrahedron in ASCII STL. STL normals are per face, so the two corners the
  // facets share stay separate vertices (different normals): 6 vertices, total area 1 m².
  const fs::path stl = write_text("two.stl",
                                  "solid t\nfacet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 0 1 0\nvertex 1 0 0\n"
                                  "endloop\nendfacet\nfacet normal 0 -1 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                                  "vertex 0 0 1\nendloop\nendfacet\nendsolid t\n");
  const TriangleMesh s = load_mesh(stl);
  ASSERT_EQ(s.triangles.size(), 2u);
  EXPECT_EQ(s.positions.size(), 6u);
  double area = 0;
  for (const auto& t : s.triangles) {
    area += 0.5 * (s.positions[t[1]] - s.positions[t[0]]).cross(s.positions[t[2]] - s.positions[t[0]]).norm();
  }
  EXPECT_NEAR(area, 1.0, 1e-6);
}

TEST_F(MeshIo, LoadErrorsNameTheFile) {
  const fs::path missing = dir_ / "missing.obj";
  try {
    (void)load_mesh(missing);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  const fs::path garbage = write_text("garbage.ply", "ply\nformat sideways 9.9\nelement nonsense\n\x01\x02\x03");
  try {
    (void)load_mesh(garbage);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("garbage.ply"), std::string::npos) << e.what();
  }
  // An OBJ whose texture is gone.
  save_mesh_obj(dir_ / "patch.obj", wavy_patch());
  fs::remove(dir_ / "patch.png");
  try {
    (void)load_mesh(dir_ / "patch.obj");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("patch.png"), std::string::npos) << e.what();
  }
}

TEST(TriangleMeshValidate, NamesTheFirstProblem) {
  auto expect_error = [](const TriangleMesh& m, const std::string& words) {
    try {
      m.validate();
      ADD_FAILURE() << "no error, expected '" << words << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  EXPECT_NO_THROW(wavy_patch().validate());
  TriangleMesh m = wavy_patch();
  m.triangles[5][1] = static_cast<int>(m.positions.size());
  expect_error(m, "triangle 5 has vertex index");
  m = wavy_patch();
  m.positions[3].y() = std::nanf("");
  expect_error(m, "position 3 is not finite");
  m = wavy_patch();
  m.normals.pop_back();
  expect_error(m, "normals: expected");
  m = wavy_patch();
  m.uvs.push_back(Eigen::Vector2f::Zero());
  expect_error(m, "uvs: expected");
  m = wavy_patch();
  m.triangles[0] = Eigen::Vector3i(4, 4, 5);
  expect_error(m, "triangle 0 repeats a vertex");
  expect_error(TriangleMesh{}, "degenerate");
  m = wavy_patch();
  for (auto& p : m.positions) p = Eigen::Vector3f::Ones();
  expect_error(m, "zero area");
  m = wavy_patch();
  m.texture.rgb.resize(10);
  expect_error(m, "texture");
  EXPECT_THROW(save_mesh_obj(fs::temp_directory_path() / "vbic_never.obj", m), std::invalid_argument);
  EXPECT_FALSE(fs::exists(fs::temp_directory_path() / "vbic_never.obj"));
}

}  // namespace
}  // namespace vbic::io

namespace vbic::io {
namespace {

std::string load_error(const std::filesystem::path& p) {
  try {
    (void)load_mesh(p);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return {};
}

// A PLY header that stops before 'end_header' hung assimp 5.2.5's reader (a seek loop); our own
// header check fails first, naming the file. Counts the file cannot hold fail the same way.
TEST_F(MeshIo, PlyHeadersAreCheckedBeforeAssimp) {
  const std::string header = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                             "property float z\nelement face 1\nproperty list uchar int vertex_indices\n";
  const fs::path cut = write_text("cut.ply", header);
  std::string m = load_error(cut);
  EXPECT_NE(m.find("mesh '" + cut.string() + "': PLY: not a PLY file (the header stops before its 'end_header' line)"),
            std::string::npos) << m;
  // The same without the '.ply' name: assimp sniffs the magic, so do we.
  const fs::path sniffed = write_text("cut.mesh", header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  m = load_error(sniffed);
  EXPECT_NE(m.find("unknown header keyword '0' (header line 9"), std::string::npos) << m;
  const fs::path many = write_text("many.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
                                               "property float y\nproperty float z\nelement face 4000000000\n"
                                               "property list uchar int vertex_indices\nend_header\n" +
                                               std::string(36, '\0'));
  m = load_error(many);
  EXPECT_NE(m.find("the header announces 4000000000 'face' items (header line 7), more than the file can hold"),
            std::string::npos) << m;
  const fs::path count = write_text("count.ply", "ply\nformat ascii 1.0\nelement vertex 3e0\nproperty float x\nend_header\n");
  m = load_error(count);
  EXPECT_NE(m.find("the count '3e0' is not a whole number (header line 3"), std::string::npos) << m;
  // Faces that are no polygons, or name no vertex, made assimp abort (ai_assert, SIGABRT).
  const std::string ok_header = header + "end_header\n0 0 0\n1 0 0\n0 1 0\n";
  m = load_error(write_text("line.ply", ok_header + "2 0 1\n"));
  EXPECT_NE(m.find("PLY: face 0 has 2 vertex indices; expected at least 3 (a polygon)"), std::string::npos) << m;
  m = load_error(write_text("index.ply", ok_header + "3 0 1 7\n"));
  EXPECT_NE(m.find("PLY: face 0: vertex index 7.000000 is not one of the 3 vertices"), std::string::npos) << m;
  m = load_error(write_text("junk.ply", header + "end_header\n0 0 0double\n1 0 0\n0 1 0\n3 0 1 2\n"));
  EXPECT_NE(m.find("PLY: vertex 0: 'double' after its values; expected each item on one line"), std::string::npos) << m;
  // A lone '\r' ends a line for assimp, which then aborted in its triangulation (found by tests/fuzz).
  m = load_error(write_text("cr.ply", header + "end_header\n0 0 0\n1 0\r 0\n0 1 0\n3 0 1 2\n"));
  EXPECT_NE(m.find("PLY: the line of vertex 1 ends before its values do"), std::string::npos) << m;
  EXPECT_EQ(load_mesh(write_text("crlf.ply", header + "end_header\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n")).triangles.size(), 1u);
  // A complete header still loads through assimp.
  EXPECT_EQ(load_mesh(write_text("ok.ply", header + "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")).triangles.size(), 1u);
}

TEST(TriangleMeshValidate, RejectsEmptyNonFiniteAndHugeInputs) {
  const auto tri = [] {
    TriangleMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    m.triangles = {{0, 1, 2}};
    return m;
  };
  const auto with = [&](auto change) {
    return [=] {
      TriangleMesh m = tri();
      change(m);
      m.validate();
    };
  };
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  vbic::testing::expect_all_rejected({
      {"empty", [] { TriangleMesh{}.validate(); }, "degenerate"},
      {"no triangles", with([](auto& m) { m.triangles.clear(); }), "degenerate"},
      {"position NaN", with([&](auto& m) { m.positions[1].x() = nan; }), "position 1"},
      {"position inf", with([&](auto& m) { m.positions[2].z() = -inf; }), "position 2"},
      {"position 1e30", with([](auto& m) { m.positions[0].y() = 1e30f; }), "position 0"},
      {"position FLT_MAX", with([](auto& m) { m.positions[0].y() = std::numeric_limits<float>::max(); }), "position 0"},
      {"index -1", with([](auto& m) { m.triangles[0][1] = -1; }), "vertex index -1"},
      {"index 2^31-1", with([](auto& m) { m.triangles[0][2] = 2147483647; }), "vertex index 2147483647"},
      {"repeated vertex", with([](auto& m) { m.triangles[0][2] = 0; }), "repeats"},
      {"zero area", with([](auto& m) { m.positions[2] = {2, 0, 0}; }), "zero area"},
      {"normals count", with([](auto& m) { m.normals = {{0, 0, 1}}; }), "normals"},
      {"normal NaN", with([&](auto& m) { m.normals.assign(3, {0, 0, nan}); }), "normals 0"},
      {"uv inf", with([&](auto& m) { m.uvs.assign(3, {inf, 0}); }), "uvs 0"},
      {"texture bytes", with([](auto& m) { m.texture = RgbImage{4, 4, std::vector<std::uint8_t>(3)}; }), "texture"},
      {"texture -2 x -2 (the byte count wraps to 12)", with([](auto& m) { m.texture = RgbImage{-2, -2, std::vector<std::uint8_t>(12)}; }), "texture"},
      {"diffuse NaN", with([&](auto& m) { m.diffuse_rgb.x() = nan; }), "diffuse_rgb"},
      {"diffuse 2", with([](auto& m) { m.diffuse_rgb.y() = 2; }), "diffuse_rgb"},
      {"save an invalid mesh", [] { save_mesh_obj(std::filesystem::temp_directory_path() / "vbic_never.obj", TriangleMesh{}); }, "degenerate"},
  });
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::temp_directory_path() / "vbic_never.obj"));
  vbic::testing::expect_all_rejected<std::runtime_error>({
      {"load an empty path", [] { (void)load_mesh(""); }, ""},
      {"load a missing file", [] { (void)load_mesh("/nonexistent/vbic.obj"); }, "vbic.obj"},
  });
}

}  // namespace
}  // namespace vbic::io
