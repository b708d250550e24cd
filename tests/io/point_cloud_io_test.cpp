#include "vbic/io/point_cloud_io.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

namespace vbic::io {
namespace {

namespace fs = std::filesystem;

class PointCloudIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vbic_io_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                        "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write_text(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  fs::path dir_;
};

geometry::PointCloud random_cloud(std::size_t n) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-2, 2);
  geometry::PointCloud c;
  for (std::size_t i = 0; i < n; ++i) c.points.emplace_back(u(rng), u(rng), u(rng));
  return c;
}

TEST_F(PointCloudIo, BinaryPlyRoundTripsAtFloatPrecision) {
  const geometry::PointCloud c = random_cloud(1000);
  write_point_cloud_ply(dir_ / "c.ply", c);
  const geometry::PointCloud r = read_point_cloud(dir_ / "c.ply");
  ASSERT_EQ(r.size(), c.size());
  for (std::size_t i = 0; i < c.size(); ++i) EXPECT_LT((r.points[i] - c.points[i]).norm(), 1e-6);
  // Nothing but the file itself is left in the directory (no temporary).
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(PointCloudIo, ReadsAsciiPlyWithExtraProperties) {
  const auto p = write_text("a.ply",
                            "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                            "property float z\nproperty uchar red\nend_header\n1 2 3 255\n-4 5.5 6e-1 0\n");
  const geometry::PointCloud r = read_point_cloud(p);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r.points[1], Eigen::Vector3d(-4, 5.5, 0.6));  // ASCII values are read as doubles
}

TEST_F(PointCloudIo, ReadsAsciiPcd) {
  const auto p = write_text("a.pcd",
                            "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
                            "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n0.5 1 2\n3 4 5\n");
  const geometry::PointCloud r = read_point_cloud(p);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r.points[0], Eigen::Vector3d(0.5, 1, 2));
}

TEST_F(PointCloudIo, ReadsXyzWithCommentsCommasAndExtraColumns) {
  const auto p = write_text("a.xyz", "# x y z\n1 2 3\n\n  4,5,6\n+7 -8 9.5 0.1 0.2\r\n");
  const geometry::PointCloud r = read_point_cloud(p);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r.points[2], Eigen::Vector3d(7, -8, 9.5));
}

void expect_error(const fs::path& p, const std::string& fragment) {
  try {
    (void)read_point_cloud(p);
    FAIL() << "expected an error for " << p;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST_F(PointCloudIo, ReportsBadFilesClearly) {
  expect_error(dir_ / "missing.ply", "no such file");
  expect_error(write_text("b.xyz", "1 2 3\n4 five 6\n"), "line 2");
  expect_error(write_text("c.xyz", "# nothing\n"), "no points");
  expect_error(write_text("d.xyz", "1 2 nan\n"), "non-finite");
  expect_error(write_text("e.obj", "v 1 2 3\n"), "unknown extension");
  expect_error(write_text("f.ply", "this is not a ply file\n"), "not a PLY file");
  expect_error(write_text("g.pcd", "garbage\n"), "not a PCD header");
  expect_error(dir_, "not a regular file");
}

}  // namespace
}  // namespace vbic::io

namespace vbic::io {
namespace {

TEST_F(PointCloudIo, ReadsBinaryBigEndianPlyWithFacesAfterVertices) {
  std::string s = "ply\nformat binary_big_endian 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
                  "property double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  for (double v : {1.0, 2.0, 3.0, -1.5, 0.25, 8.0}) {
    char b[8];
    std::memcpy(b, &v, 8);
    std::reverse(b, b + 8);
    s.append(b, 8);
  }
  s += std::string("\x02\x00\x00\x00\x00\x00\x00\x00\x01", 9);
  const geometry::PointCloud r = read_point_cloud(write_text("be.ply", s));
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r.points[1], Eigen::Vector3d(-1.5, 0.25, 8.0));
}

TEST_F(PointCloudIo, ReadsBinaryPcdWithExtraFields) {
  std::string s = "VERSION .7\nFIELDS x y z intensity\nSIZE 4 4 4 2\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 2\n"
                  "HEIGHT 1\nPOINTS 2\nDATA binary\n";
  for (int i = 0; i < 2; ++i) {
    const float v[3] = {1.0f + i, 2.0f, -3.0f};
    s.append(reinterpret_cast<const char*>(v), 12);
    s.append("\x07\x00", 2);
  }
  const geometry::PointCloud r = read_point_cloud(write_text("b.pcd", s));
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r.points[1], Eigen::Vector3d(2, 2, -3));
}

TEST_F(PointCloudIo, RejectsTruncatedOrImpossibleData) {
  expect_error(write_text("t.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\n"
                                   "property float x\nproperty float y\nproperty float z\nend_header\n1234"),
               "more than the file can hold");
  expect_error(write_text("u.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                                   "property float z\nend_header\n1 2 3\n4 5\n"),
               "data ends");
  expect_error(write_text("v.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n"),
               "lacks an x, y or z");
  expect_error(write_text("t.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 5\nDATA binary\nabc"),
               "more than the file can hold");
  expect_error(write_text("w.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2\n"), "point 0");
}

}  // namespace
}  // namespace vbic::io

namespace vbic::io {
namespace {

// Hostile headers found in review: each must be a clear error, never a crash or a huge
// allocation.
TEST_F(PointCloudIo, SurvivesHostileHeaders) {
  expect_error(write_text("h1.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 0\nPOINTS 1\nDATA ascii\n1 2\n"),
               "COUNT");
  expect_error(write_text("h2.pcd", "FIELDS a x y z b\nSIZE 4 4 4 4 4\nTYPE F F F F F\n"
                                    "COUNT 274877906944 1 1 1 4611685743549480960\nPOINTS 1\nDATA binary\n012345678901"),
               "COUNT");
  std::string compressed = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 357913941\nDATA binary_compressed\n";
  const std::uint32_t sizes[2] = {0, 4294967292u};
  compressed.append(reinterpret_cast<const char*>(sizes), 8);
  expect_error(write_text("h3.pcd", compressed), "compressed");
  expect_error(write_text("h4.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii"), "point 0");
  expect_error(write_text("h5.ply", "ply\nformat ascii 1.0\nelement junk 9000000000000000000\nproperty float q\n"
                                    "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n"),
               "more than the file can hold");
  const geometry::PointCloud ok = read_point_cloud(write_text(
      "h6.ply", "ply\nformat ascii 1.0\nelement empty 9000000000000000000\nelement vertex 1\nproperty float x\n"
                "property float y\nproperty float z\nend_header\n1 2 3\n"));
  EXPECT_EQ(ok.size(), 1u);
}

}  // namespace
}  // namespace vbic::io

namespace vbic::io {
namespace {

const std::string kPlyTail = "\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n";

// Counts were read with '>>', which stops at the first non-digit: "1e3", "1,2" and "1e-320"
// all loaded one vertex, as did PCD "POINTS 1e308". Each count is now a whole token.
TEST_F(PointCloudIo, HeaderCountsAreWholeTokens) {
  for (const std::string count : {"1e3", "1,2", "1e-320", "-1", "+1", "0x10", "1.0", "99999999999999999999"}) {
    expect_error(write_text("c.ply", "ply\nformat ascii 1.0\nelement vertex " + count + kPlyTail),
                 "PLY: the count '" + count + "' is not a whole number (header line 3 'element vertex " + count +
                     "'); expected 'element <name> <count>'");
  }
  expect_error(write_text("d.ply", "ply\nformat ascii 1.0\nelement vertex 1 2" + kPlyTail),
               "malformed element line (header line 3");
  const std::string fields = "FIELDS x y z\n";
  expect_error(write_text("p.pcd", fields + "SIZE 4 4 4\nTYPE F F F\nPOINTS 1e308\nDATA ascii\n1 2 3\n"),
               "PCD: POINTS value '1e308' is not a whole number (header line 4); expected decimal digits");
  expect_error(write_text("s.pcd", fields + "SIZE 4 abc 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n"),
               "PCD: SIZE value 'abc' is not a whole number (header line 2)");
  expect_error(write_text("s3.pcd", fields + "SIZE 4 3 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n"),
               "SIZE 3 (header line 2): expected 1, 2, 4 or 8 bytes");
  expect_error(write_text("t.pcd", fields + "SIZE 4 4 4\nTYPE F Q F\nPOINTS 1\nDATA ascii\n1 2 3\n"),
               "TYPE 'Q' (header line 3): expected F, I or U");
  expect_error(write_text("n.pcd", fields + "SIZE 4 4 4\nTYPE F F F\nCOUNT 1 99999999999999999999 1\nPOINTS 1\nDATA ascii\n1 2 3\n"),
               "PCD: COUNT value '99999999999999999999' is not a whole number (header line 4)");
  expect_error(write_text("w.pcd", fields + "SIZE 4 4 4\nTYPE F F F\nWIDTH 1.5\nDATA ascii\n1 2 3\n"),
               "PCD: WIDTH value '1.5' is not a whole number (header line 4)");
  expect_error(write_text("wh.pcd", fields + "SIZE 4 4 4\nTYPE F F F\nWIDTH 4294967296\nHEIGHT 4294967296\nDATA ascii\n1 2 3\n"),
               "WIDTH 4294967296 times HEIGHT 4294967296 overflows");
  expect_error(write_text("pp.pcd", fields + "SIZE 4 4 4\nTYPE F F F\nPOINTS 1 2\nDATA ascii\n1 2 3\n"),
               "POINTS takes one whole number (header line 4), got 2 values");
  // A compressed block whose points × stride wraps around 2^64 to the stored size.
  std::string wrap = fields + "SIZE 4 4 4\nTYPE F F F\nPOINTS 4611686018427387904\nDATA binary_compressed\n";
  const std::uint32_t sizes[2] = {1, 0};
  wrap.append(reinterpret_cast<const char*>(sizes), 8);
  wrap += '\0';
  expect_error(write_text("wrap.pcd", wrap), "more than a compressed block can hold");
  // Data errors name the item, and quote only printable text.
  expect_error(write_text("m.ply", "ply\nformat ascii 1.0\nelement vertex 2" + kPlyTail + "4 \x01x 6\n"),
               "PLY: malformed number in the data (vertex 1): '?x'; expected a decimal number");
  expect_error(write_text("e.ply", "ply\nformat ascii 1.0\nelement vertex 2" + kPlyTail),
               "the data ends before the header's element counts are met (vertex 1)");
  expect_error(write_text("q.pcd", fields + "SIZE 4 4 4\nTYPE F F F\nPOINTS \x02\nDATA ascii\n1 2 3\n"),
               "POINTS value '?' is not a whole number");
  // Valid files still read; a comment may mention end_header.
  const geometry::PointCloud ok =
      read_point_cloud(write_text("ok.ply", "ply\nformat ascii 1.0\ncomment no end_header here\nelement vertex 1" + kPlyTail));
  ASSERT_EQ(ok.size(), 1u);
  EXPECT_EQ(ok.points[0], Eigen::Vector3d(1, 2, 3));
}

// A 1e308 (typed, or a binary file misread) crashed the projection's index; the readers refuse
// any coordinate beyond ±1e6 m with the point's index.
TEST_F(PointCloudIo, CoordinatesBeyondTheBoundAreRefused) {
  const std::string expected = "point 1 (1e+308, 0, 0) is beyond the coordinate bound; expected |x|, |y|, |z| <= 1e+06 m";
  expect_error(write_text("a.xyz", "0 0 0\n1e308 0 0\n"), expected);
  expect_error(write_text("a.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                                   "property float z\nend_header\n0 0 0\n1e308 0 0\n"),
               expected);
  expect_error(write_text("a.pcd", "FIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nPOINTS 2\nDATA ascii\n0 0 0\n1e308 0 0\n"), expected);
  expect_error(write_text("b.xyz", "0 0 -1000000.5\n"), "point 0 (0, 0, -1e+06) is beyond the coordinate bound");
  EXPECT_EQ(read_point_cloud(write_text("c.xyz", "0 0 -1000000\n")).size(), 1u);
}

TEST_F(PointCloudIo, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const fs::path ply = dir_ / "out.ply";
  const auto cloud_with = [](Eigen::Vector3d p) { return geometry::PointCloud{{{0, 0, 0}, {1, 2, 3}, p}}; };
  vbic::testing::expect_all_rejected({
      {"NaN point", [&] { write_point_cloud_ply(ply, cloud_with({kNaN, 0, 0})); }, "point 2"},
      {"inf point", [&] { write_point_cloud_ply(ply, cloud_with({0, kInf, 0})); }, "point 2"},
      {"1e300 point (beyond float)", [&] { write_point_cloud_ply(ply, cloud_with({0, 0, kHuge})); }, "point 2"},
  });
  EXPECT_FALSE(fs::exists(ply));
  vbic::testing::expect_all_rejected<std::runtime_error>({
      {"empty path", [] { (void)read_point_cloud(""); }, ""},
      {"missing file", [&] { (void)read_point_cloud(dir_ / "nope.ply"); }, "nope.ply"},
  });
  // An empty cloud is a valid (if useless) file; reading it back says it has no points.
  write_point_cloud_ply(ply, geometry::PointCloud{});
  vbic::testing::expect_rejected<std::runtime_error>({"no points", [&] { (void)read_point_cloud(ply); }, "no points"});
}

}  // namespace
}  // namespace vbic::io
