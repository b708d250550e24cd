#include "vbic/scenario/mesh_ground_truth.hpp"

#include "vbic/geometry/so3.hpp"
#include "vbic/io/triangle_mesh.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <Eigen/Geometry>

#include <bit>
#include <random>
#include <string>

namespace vbic::scenario {
namespace {

// A unit square in z = 0 of two triangles, placed 1 m up and turned 90° about x.
TEST(MeshGroundTruth, ClosestPointsMatchTheGeometryInsideOnEdgesAndAtCorners) {
  io::TriangleMesh square;
  square.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  square.triangles = {{0, 1, 2}, {0, 2, 3}};
  geometry::Posed X_WT = geometry::Posed::Identity();
  X_WT.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  X_WT.translation() = Eigen::Vector3d(0, 0, 1);
  const MeshGroundTruth truth(square, X_WT);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-0.5, 1.5);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d p_T(u(rng), u(rng), u(rng) - 0.5);
    // Exact: clamp onto the square in its own frame.
    const Eigen::Vector3d q_T(std::clamp(p_T.x(), 0.0, 1.0), std::clamp(p_T.y(), 0.0, 1.0), 0.0);
    const ClosestPoint c = truth.closest(X_WT * p_T);
    EXPECT_NEAR(c.distance_m, (p_T - q_T).norm(), 1e-12) << k;
    EXPECT_LT((c.p_W - X_WT * q_T).norm(), 1e-12) << k;
    EXPECT_NEAR(std::abs(c.n_W.dot(X_WT.linear() * Eigen::Vector3d::UnitZ())), 1.0, 1e-12);
  }
  EXPECT_THROW((void)truth.closest(Eigen::Vector3d::Constant(NAN)), std::invalid_argument);
}

bool same_bits(const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
  for (int i = 0; i < 3; ++i) {
    if (std::bit_cast<std::uint64_t>(x[i]) != std::bit_cast<std::uint64_t>(y[i])) return false;
  }
  return true;
}

// The hierarchy must give the answer the loop over every triangle gave, to the last bit.
void expect_same(const ClosestPoint& x, const ClosestPoint& y, std::size_t k) {
  ASSERT_EQ(std::bit_cast<std::uint64_t>(x.distance_m), std::bit_cast<std::uint64_t>(y.distance_m))
      << k << ": " << x.distance_m << " vs " << y.distance_m;
  ASSERT_TRUE(same_bits(x.p_W, y.p_W)) << k;
  ASSERT_TRUE(same_bits(x.n_W, y.n_W)) << k;
}

// Points on the mesh (its vertices, edge midpoints, inside faces), just off it, a few
// centimetres off, and far away.
std::vector<Eigen::Vector3d> queries_near(const io::TriangleMesh& mesh, const geometry::Posed& X_WT, int n,
                                          std::mt19937_64& rng) {
  std::uniform_int_distribution<std::size_t> pick(0, mesh.triangles.size() - 1);
  std::uniform_real_distribution<double> u(0, 1), s(-1, 1);
  std::vector<Eigen::Vector3d> q;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3i& f = mesh.triangles[pick(rng)];
    const Eigen::Vector3d a = X_WT * mesh.positions[f[0]].cast<double>(), b = X_WT * mesh.positions[f[1]].cast<double>(),
                          c = X_WT * mesh.positions[f[2]].cast<double>();
    double wb = u(rng), wc = u(rng);
    if (wb + wc > 1) wb = 1 - wb, wc = 1 - wc;
    const Eigen::Vector3d on = a + wb * (b - a) + wc * (c - a), off(s(rng), s(rng), s(rng));
    const double scale[] = {0, 0, 0, 1e-4, 3e-2, 5.0};
    q.push_back(k % 6 == 0 ? a : k % 6 == 1 ? Eigen::Vector3d(0.5 * (a + b)) : Eigen::Vector3d(on + scale[k % 6] * off));
  }
  return q;
}

TEST(MeshGroundTruth, EqualsTheBruteForceLoopOnEveryBundledTarget) {
  std::mt19937_64 rng(4);
  for (const char* name : {"blade", "board", "dome", "freeform", "half_cylinder", "pipe"}) {
    const io::TriangleMesh mesh =
        io::load_mesh(std::string("data/targets/") + name + "/" + name + ".obj");
    geometry::Posed X_WT = geometry::Posed::Identity();
    X_WT.linear() = geometry::exp_so3(Eigen::Vector3d(0.3, -0.2, 1.1));
    X_WT.translation() = Eigen::Vector3d(1.2, -0.4, 1.5);
    const MeshGroundTruth truth(mesh, X_WT);
    const std::vector<Eigen::Vector3d> queries = queries_near(mesh, X_WT, 600, rng);
    const std::vector<ClosestPoint> batch = truth.closest(queries, 2);
    ASSERT_EQ(batch.size(), queries.size());
    for (std::size_t k = 0; k < queries.size(); ++k) {
      const ClosestPoint brute = truth.closest_brute_force(queries[k]);
      expect_same(truth.closest(queries[k]), brute, k);
      expect_same(batch[k], brute, k);
      if (::testing::Test::HasFatalFailure()) FAIL() << name;
    }
  }
}

// Random meshes with shared vertices, without normals (face normals: ties between faces must
// go to the first, as in the loop) and with a few degenerate triangles among them.
TEST(MeshGroundTruth, EqualsTheBruteForceLoopOnRandomMeshes) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  for (int trial = 0; trial < 6; ++trial) {
    io::TriangleMesh mesh;
    const int n = 20 + 400 * trial;
    for (int i = 0; i < n; ++i) mesh.positions.emplace_back(u(rng), u(rng), 0.2f * u(rng));
    std::uniform_int_distribution<int> pick(0, n - 1);
    for (int t = 0; t < 3 * n; ++t) {
      const int a = pick(rng), b = pick(rng), c = pick(rng);
      if (a != b && b != c && c != a) mesh.triangles.emplace_back(a, b, c);
    }
    mesh.positions.emplace_back(0.1f, 0.1f, 0.1f);  // a collinear triangle, and a sliver
    mesh.positions.emplace_back(0.2f, 0.2f, 0.2f);
    mesh.positions.emplace_back(0.3f, 0.3f, 0.3f);
    mesh.positions.emplace_back(0.3f, 0.3f, 0.3001f);
    mesh.triangles.emplace_back(n, n + 1, n + 2);
    mesh.triangles.emplace_back(n, n + 1, n + 3);
    if (trial % 2) {
      for (const Eigen::Vector3f& p : mesh.positions) mesh.normals.push_back((p + Eigen::Vector3f(0, 0, 2)).normalized());
    }
    const MeshGroundTruth truth(mesh, geometry::Posed::Identity());
    const std::vector<Eigen::Vector3d> queries = queries_near(mesh, geometry::Posed::Identity(), 1500, rng);
    for (std::size_t k = 0; k < queries.size(); ++k) {
      expect_same(truth.closest(queries[k]), truth.closest_brute_force(queries[k]), k);
      if (::testing::Test::HasFatalFailure()) FAIL() << "trial " << trial;
    }
  }
}

TEST(MeshGroundTruth, ASingleTriangleAndBadInput) {
  io::TriangleMesh one;
  one.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  one.triangles = {{0, 1, 2}};
  const MeshGroundTruth truth(one, geometry::Posed::Identity());
  const ClosestPoint c = truth.closest(Eigen::Vector3d(0.25, 0.25, -2));
  EXPECT_EQ(c.distance_m, 2.0);
  EXPECT_EQ(c.p_W, Eigen::Vector3d(0.25, 0.25, 0));
  EXPECT_EQ(c.n_W, Eigen::Vector3d::UnitZ());
  expect_same(c, truth.closest_brute_force(Eigen::Vector3d(0.25, 0.25, -2)), 0);

  EXPECT_THROW(MeshGroundTruth(io::TriangleMesh{}, geometry::Posed::Identity()), std::invalid_argument);
  geometry::Posed bad = geometry::Posed::Identity();
  bad.linear() *= 2;
  EXPECT_THROW(MeshGroundTruth(one, bad), std::invalid_argument);
  const std::vector<Eigen::Vector3d> points = {{0, 0, 0}, {NAN, 0, 0}};
  EXPECT_THROW((void)truth.closest(points, 1), std::invalid_argument);
  EXPECT_THROW((void)truth.closest(std::span(points).first(1), 0), std::invalid_argument);
  EXPECT_THROW((void)truth.closest_brute_force(points[1]), std::invalid_argument);
}

TEST(MeshGroundTruth, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  io::TriangleMesh tri;
  tri.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  tri.triangles = {{0, 1, 2}};
  io::TriangleMesh far = tri;
  far.positions[2].z() = 1e30f;
  geometry::Posed nan_pose = geometry::Posed::Identity(), sheared = nan_pose, distant = nan_pose;
  nan_pose.translation().y() = kNaN;
  sheared.linear()(1, 0) = 0.3;
  distant.translation().x() = 2e6;  // the mesh's corners would land beyond ±1e6 m
  const MeshGroundTruth truth(tri, geometry::Posed::Identity());
  const std::vector<Eigen::Vector3d> points{{0.2, 0.2, 1}, {0, kHuge, 0}};
  vbic::testing::expect_all_rejected({
      {"empty mesh", [] { MeshGroundTruth t(io::TriangleMesh{}, geometry::Posed::Identity()); }, "degenerate"},
      {"mesh 1e30 away", [&] { MeshGroundTruth t(far, geometry::Posed::Identity()); }, "position 2"},
      {"pose NaN", [&] { MeshGroundTruth t(tri, nan_pose); }, "X_WT"},
      {"pose sheared", [&] { MeshGroundTruth t(tri, sheared); }, "X_WT"},
      {"pose 2e6 m away", [&] { MeshGroundTruth t(tri, distant); }, "1e6"},
      {"closest NaN", [&] { (void)truth.closest(Eigen::Vector3d(kNaN, 0, 0)); }, "finite"},
      {"closest inf", [&] { (void)truth.closest(Eigen::Vector3d(0, 0, kInf)); }, "finite"},
      {"closest 1e300", [&] { (void)truth.closest(Eigen::Vector3d(kHuge, 0, 0)); }, "1e+150"},
      {"batch with 1e300", [&] { (void)truth.closest(points); }, "point 1"},
      {"threads 0", [&] { (void)truth.closest(points, 0); }, "threads"},
      {"brute force NaN", [&] { (void)truth.closest_brute_force(Eigen::Vector3d(kNaN, 0, 0)); }, "finite"},
  });
  EXPECT_TRUE(truth.closest(std::vector<Eigen::Vector3d>{}).empty());
}

}  // namespace
}  // namespace vbic::scenario
