#include "vbic/geometry/triangle_bvh.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <bit>
#include <cmath>
#include <random>

namespace vbic::geometry {
namespace {

// Bit for bit: the hierarchy must give the loop's very answer, not a close one.
::testing::AssertionResult same_bits(const TriangleHit& x, const TriangleHit& y) {
  const auto bits = [](const Eigen::Vector3d& v) {
    return std::array{std::bit_cast<std::uint64_t>(v[0]), std::bit_cast<std::uint64_t>(v[1]),
                      std::bit_cast<std::uint64_t>(v[2])};
  };
  if (x.triangle != y.triangle || std::bit_cast<std::uint64_t>(x.distance) != std::bit_cast<std::uint64_t>(y.distance) ||
      bits(x.point) != bits(y.point) || bits(x.barycentric) != bits(y.barycentric)) {
    return ::testing::AssertionFailure() << "triangle " << x.triangle << " vs " << y.triangle << ", distance "
                                         << x.distance << " vs " << y.distance << " (difference "
                                         << x.distance - y.distance << ")";
  }
  return ::testing::AssertionSuccess();
}

Eigen::Vector3d random_in(std::mt19937_64& rng, double half) {
  std::uniform_real_distribution<double> u(-half, half);
  return {u(rng), u(rng), u(rng)};
}

// A height field z = 0.1 sin(3x) cos(2y) on [0, 1]², two triangles per cell: shared vertices
// and edges give exact ties, which must go to the lower index as in the loop.
std::vector<Triangle3> height_field(int cells) {
  const auto vertex = [&](int i, int j) {
    const double x = static_cast<double>(i) / cells, y = static_cast<double>(j) / cells;
    return Eigen::Vector3d(x, y, 0.1 * std::sin(3 * x) * std::cos(2 * y));
  };
  std::vector<Triangle3> soup;
  for (int i = 0; i < cells; ++i) {
    for (int j = 0; j < cells; ++j) {
      soup.push_back({vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1)});
      soup.push_back({vertex(i, j), vertex(i + 1, j + 1), vertex(i, j + 1)});
    }
  }
  return soup;
}

// Queries of every kind: on the surface (corners, edge points, inside), just off it, and far.
std::vector<Eigen::Vector3d> queries_for(const std::vector<Triangle3>& soup, std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> u(0, 1);
  std::uniform_int_distribution<std::size_t> pick(0, soup.size() - 1);
  std::vector<Eigen::Vector3d> q;
  for (int k = 0; k < n; ++k) {
    const Triangle3& t = soup[pick(rng)];
    double wa = u(rng), wb = u(rng);
    if (wa + wb > 1) wa = 1 - wa, wb = 1 - wb;
    const Eigen::Vector3d on = t.a + wa * (t.b - t.a) + wb * (t.c - t.a);
    switch (k % 6) {
      case 0: q.push_back(t.a); break;
      case 1: q.push_back(0.5 * (t.b + t.c)); break;
      case 2: q.push_back(on); break;
      case 3: q.push_back(on + random_in(rng, 1e-3)); break;
      case 4: q.push_back(on + random_in(rng, 0.1)); break;
      default: q.push_back(random_in(rng, 1e3)); break;
    }
  }
  return q;
}

void expect_equal_to_brute_force(const std::vector<Triangle3>& soup, const std::vector<Eigen::Vector3d>& queries) {
  const TriangleBvh bvh(soup);
  for (std::size_t k = 0; k < queries.size(); ++k) {
    ASSERT_TRUE(same_bits(bvh.closest(queries[k]), closest_brute_force(soup, queries[k]))) << "query " << k;
  }
}

TEST(TriangleBvh, EqualsBruteForceOnRandomSoups) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 8; ++trial) {
    std::vector<Triangle3> soup;
    const int n = 1 + 300 * trial;
    const double size = trial % 2 ? 0.01 : 0.3;  // small triangles and overlapping large ones
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d a = random_in(rng, 1.0);
      soup.push_back({a, a + random_in(rng, size), a + random_in(rng, size)});
    }
    expect_equal_to_brute_force(soup, queries_for(soup, rng, 2000));
  }
}

TEST(TriangleBvh, EqualsBruteForceWithTiesOnAHeightField) {
  std::mt19937_64 rng(3);
  const std::vector<Triangle3> soup = height_field(40);
  std::vector<Eigen::Vector3d> queries = queries_for(soup, rng, 3000);
  for (int i = 0; i <= 40; i += 5) {  // grid vertices, above and on: up to six triangles tie
    queries.emplace_back(i / 40.0, 0.5, 1.0);
    queries.push_back(soup[static_cast<std::size_t>(i) * 80 % soup.size()].c);
  }
  expect_equal_to_brute_force(soup, queries);
}

TEST(TriangleBvh, EqualsBruteForceWithDegenerateTriangles) {
  std::mt19937_64 rng(11);
  std::vector<Triangle3> soup = height_field(12);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d a = random_in(rng, 1.0), d = random_in(rng, 0.2);
    soup.push_back({a, a, a});                                   // a point
    soup.push_back({a, a + d, a + 2 * d});                       // collinear
    soup.push_back({a, a + d, a});                               // a repeated corner
    soup.push_back({a, a + d, a + 0.5 * d + random_in(rng, 1e-9)});  // a sliver
  }
  const TriangleBvh bvh(soup);
  // The collinear ones and the slivers are tested on every query; a repeated corner is safe
  // in the tree.
  EXPECT_EQ(bvh.sliver_count(), 400u);
  expect_equal_to_brute_force(soup, queries_for(soup, rng, 3000));
}

TEST(TriangleBvh, OnlyDegenerateTrianglesGiveTheLoopsAnswer) {
  std::mt19937_64 rng(5);
  const Eigen::Vector3d a(0.1, 0.2, 0.3), d(0.01, 0.02, -0.03);
  const std::vector<Triangle3> soup = {{a, a + d, a + 2 * d}, {a, a, a}, {a + d, a + d, a + d}};
  expect_equal_to_brute_force(soup, queries_for(soup, rng, 200));
}

TEST(TriangleBvh, ASingleTriangle) {
  const std::vector<Triangle3> soup = {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}};
  const TriangleBvh bvh(soup);
  const TriangleHit inside = bvh.closest({0.25, 0.25, 2});
  EXPECT_EQ(inside.triangle, 0u);
  EXPECT_EQ(inside.distance, 2.0);
  EXPECT_EQ(inside.point, Eigen::Vector3d(0.25, 0.25, 0));
  const TriangleHit corner = bvh.closest({-3, -4, 0});
  EXPECT_EQ(corner.distance, 5.0);
  EXPECT_EQ(corner.barycentric, Eigen::Vector3d(1, 0, 0));
  std::mt19937_64 rng(2);
  expect_equal_to_brute_force(soup, queries_for(soup, rng, 500));
}

TEST(TriangleBvh, BatchEqualsOneByOneForAnyThreadCount) {
  std::mt19937_64 rng(9);
  const std::vector<Triangle3> soup = height_field(30);
  const std::vector<Eigen::Vector3d> queries = queries_for(soup, rng, 9000);
  const TriangleBvh bvh(soup);
  for (const int threads : {1, 2, 3}) {
    const std::vector<TriangleHit> hits = bvh.closest(queries, threads);
    ASSERT_EQ(hits.size(), queries.size());
    for (std::size_t k = 0; k < queries.size(); ++k) ASSERT_TRUE(same_bits(hits[k], bvh.closest(queries[k])));
  }
  EXPECT_TRUE(bvh.closest(std::span<const Eigen::Vector3d>{}, 2).empty());
}

TEST(TriangleBvh, RejectsBadInput) {
  EXPECT_THROW(TriangleBvh(std::vector<Triangle3>{}), std::invalid_argument);
  const Triangle3 t{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_THROW(TriangleBvh({t, {{0, 0, NAN}, {1, 0, 0}, {0, 1, 0}}}), std::invalid_argument);
  EXPECT_THROW(TriangleBvh({{{0, 0, 0}, {2e6, 0, 0}, {0, 1, 0}}}), std::invalid_argument);
  const TriangleBvh bvh({t});
  EXPECT_THROW((void)bvh.closest(Eigen::Vector3d(0, INFINITY, 0)), std::invalid_argument);
  const std::vector<Eigen::Vector3d> points = {{0, 0, 0}, {0, 0, NAN}};
  EXPECT_THROW((void)bvh.closest(points, 1), std::invalid_argument);
  EXPECT_THROW((void)bvh.closest(std::span(points).first(1), 0), std::invalid_argument);
  EXPECT_THROW((void)bvh.closest(std::span(points).first(1), 65), std::invalid_argument);
  const std::vector<Triangle3> soup = {t};
  EXPECT_THROW((void)closest_brute_force(soup, Eigen::Vector3d(NAN, 0, 0)), std::invalid_argument);
}

TEST(TriangleBvh, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const Triangle3 unit{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const auto soup_with = [&](Eigen::Vector3d corner) {
    return std::vector<Triangle3>{unit, Triangle3{{0, 0, 1}, {1, 0, 1}, corner}};
  };
  const TriangleBvh bvh({unit});
  const std::vector<Eigen::Vector3d> queries{{0.2, 0.2, 1}, {kNaN, 0, 0}};
  const std::vector<Eigen::Vector3d> far_queries{{0.2, 0.2, 1}, {0, kHuge, 0}};
  vbic::testing::expect_all_rejected({
      {"no triangles", [] { TriangleBvh b({}); }, "no triangles"},
      {"NaN corner", [&] { TriangleBvh b(soup_with({kNaN, 1, 1})); }, "triangle 1"},
      {"inf corner", [&] { TriangleBvh b(soup_with({0, kInf, 1})); }, "triangle 1"},
      {"1e300 corner", [&] { TriangleBvh b(soup_with({0, 1, kHuge})); }, "triangle 1"},
      {"NaN query", [&] { (void)bvh.closest(Eigen::Vector3d(kNaN, 0, 0)); }, "finite"},
      {"inf query", [&] { (void)bvh.closest(Eigen::Vector3d(0, -kInf, 0)); }, "finite"},
      {"1e300 query", [&] { (void)bvh.closest(Eigen::Vector3d(0, 0, kHuge)); }, "1e+150"},
      {"NaN in a batch", [&] { (void)bvh.closest(queries); }, "point 1"},
      {"1e300 in a batch", [&] { (void)bvh.closest(far_queries); }, "point 1"},
      {"0 threads", [&] { (void)bvh.closest(std::span<const Eigen::Vector3d>(), 0); }, "threads"},
      {"65 threads", [&] { (void)bvh.closest(std::span<const Eigen::Vector3d>(), 65); }, "threads"},
      {"brute force NaN", [&] { (void)closest_brute_force(std::vector<Triangle3>{unit}, Eigen::Vector3d(kNaN, 0, 0)); }, "finite"},
      {"brute force 1e300", [&] { (void)closest_brute_force(std::vector<Triangle3>{unit}, Eigen::Vector3d(kHuge, 0, 0)); }, "1e+150"},
  });
  // Far (but not overflowing) queries still agree with the loop over every triangle.
  const Eigen::Vector3d far(1e12, -3e11, 5e11);
  const TriangleHit a = bvh.closest(far), b = closest_brute_force(std::vector<Triangle3>{unit}, far);
  EXPECT_EQ(a.triangle, 0u);
  EXPECT_EQ(a.triangle, b.triangle);
  EXPECT_EQ(a.distance, b.distance);
  // An empty soup has no closest point: the documented kNone, not an exception.
  EXPECT_EQ(closest_brute_force({}, Eigen::Vector3d::Zero()).triangle, TriangleHit::kNone);
  EXPECT_TRUE(bvh.closest(std::span<const Eigen::Vector3d>()).empty());
}

}  // namespace
}  // namespace vbic::geometry
