// The trace of the paper's directed projection: the selection cylinder's points, the cuts of
// Algorithm 1 and eqs. (3)-(6), and the guarantee that asking for it changes nothing.
#include "vbic/planning/projection_trace.hpp"

#include "vbic/planning/directed_projection.hpp"

#include "support/synthetic_surfaces.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>
#include <string>

namespace vbic::planning {
namespace {

using Cut = DirectedProjectionTrace::Cut;

// 20 000 points with 1 mm of noise. On a pipe seen from above every selection cylinder holds
// its front face and its back face.
geometry::PointCloud pipe_cloud(const testing::Surface& pipe) {
  testing::CloudOptions o;
  o.points = 20000;
  o.noise_sigma_m = 0.001;
  o.seed = 3;
  return testing::sample_cloud(pipe, o);
}

ProjectionParams with(ProjectionMethod method) {
  ProjectionParams p;
  p.method = method;
  return p;
}

void expect_same(const Footpoint& a, const Footpoint& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.points_used, b.points_used);
  if (a.ok()) {
    EXPECT_EQ(a.p_WF, b.p_WF);  // bit for bit, not approximately
    EXPECT_EQ(a.n_WF, b.n_WF);
    EXPECT_EQ(a.ray_parameter, b.ray_parameter);
  }
}

// dp on a pipe (its back side in every cylinder), dp_full on a tilted board: the full-cloud
// original has no back-side rejection and settles between a pipe's faces, a miss, and two
// projections that fail alike prove nothing.
TEST(ProjectionTrace, ChangesNoFootpoint) {
  const auto pipe = testing::make_full_cylinder(0.15, 0.8);
  const auto board = testing::make_board(0.8, 30);
  for (ProjectionMethod method : {ProjectionMethod::dp, ProjectionMethod::dp_full}) {
    const testing::Surface& surface = method == ProjectionMethod::dp ? *pipe : *board;
    const DirectedProjector p(pipe_cloud(surface), surface.view_direction(), with(method));
    for (int i = 0; i < 7; ++i) {
      const Eigen::Vector3d s = surface.view_origin() + Eigen::Vector3d(-0.06 + 0.02 * i, 0.02 * i - 0.06, 0);
      DirectedProjectionTrace trace;
      SCOPED_TRACE(std::string(to_string(method)) + " ray " + std::to_string(i));
      const Footpoint traced = p.project(s, &trace);
      EXPECT_TRUE(traced.ok()) << to_string(traced.status);
      expect_same(traced, p.project(s));
      expect_same(traced, p.project(s, nullptr));
      EXPECT_EQ(static_cast<int>(trace.iterations.size()), traced.iterations);
    }
  }
}

// Off the crest of the pipe: the cylinder holds the sloping front face and the back face; the
// back side goes by the distance cut, the iteration settles on the front face, and the trace
// says so step by step.
TEST(ProjectionTrace, FollowsAlgorithmOne) {
  const auto pipe = testing::make_full_cylinder(0.15, 0.8);
  const geometry::PointCloud cloud = pipe_cloud(*pipe);
  const Eigen::Vector3d d = pipe->view_direction().normalized();
  const DirectedProjector p(cloud, d, with(ProjectionMethod::dp));
  const Eigen::Vector3d s = pipe->view_origin() + Eigen::Vector3d(0.06, 0.05, 0);
  DirectedProjectionTrace trace;
  const Footpoint f = p.project(s, &trace);
  ASSERT_TRUE(f.ok()) << to_string(f.status);
  const auto hit = pipe->intersect(s, d);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(f.ray_parameter, hit->t, 2e-3);

  EXPECT_EQ(trace.p_W_start, s);
  EXPECT_TRUE(trace.direction_W.isApprox(d));
  EXPECT_EQ(trace.cylinder_radius_m, p.params().cylinder_radius_m);
  EXPECT_FALSE(trace.whole_cloud);
  // The cylinder's points: exactly the cloud's points within ρ of the ray.
  const double rho = trace.cylinder_radius_m;
  std::size_t inside = 0;
  for (const auto& x : cloud.points) inside += ((x - s).cross(d).norm() <= rho) ? 1 : 0;
  ASSERT_EQ(trace.points.size(), inside);
  int kept = 0, back_removed = 0, back = 0;
  for (const auto& pt : trace.points) {
    const Eigen::Vector3d& x = cloud.points[static_cast<std::size_t>(pt.cloud_index)];
    EXPECT_LE((x - s).cross(d).norm(), rho);
    EXPECT_EQ(pt.cut == Cut::kept, pt.removed_after == 0);
    kept += pt.cut == Cut::kept ? 1 : 0;
    if (x.z() < 0) {  // the back face
      ++back;
      back_removed += (pt.cut == Cut::distance || pt.cut == Cut::weight_and_distance) ? 1 : 0;
      EXPECT_NE(pt.cut, Cut::kept);
    }
  }
  EXPECT_GT(back, 10);
  EXPECT_EQ(back_removed, back) << "every back-side point leaves by the distance cut";
  EXPECT_EQ(kept, f.points_used);

  // The iterations: ξ_test moves to the last ξ_proj, C_k shrinks by what each cut removed, the
  // last one stops and its estimate is the footpoint.
  ASSERT_GE(trace.iterations.size(), 2u);
  for (std::size_t j = 0; j < trace.iterations.size(); ++j) {
    const auto& it = trace.iterations[j];
    int in_set = 0;
    for (const auto& pt : trace.points) in_set += (pt.removed_after == 0 || pt.removed_after > static_cast<int>(j)) ? 1 : 0;
    EXPECT_EQ(it.working_points, in_set) << "iteration " << j + 1;
    EXPECT_LE(it.alpha_mean, it.alpha_max);
    EXPECT_GE(it.alpha_lim, it.alpha_mean);
    EXPECT_TRUE(std::isfinite(it.distance_limit_m) || it.last);
    EXPECT_EQ(it.last, j + 1 == trace.iterations.size());
    if (j == 0) {
      EXPECT_TRUE(it.p_W_test.isApprox(s, 1e-12));
    } else {
      EXPECT_TRUE(it.p_W_test.isApprox(trace.iterations[j - 1].p_W_proj, 1e-12));
      EXPECT_LE(it.working_points, trace.iterations[j - 1].working_points);
    }
    EXPECT_LT((it.p_W_proj - it.p_W_test).cross(d).norm(), 1e-9) << "ξ_proj stays on the ray";
  }
  EXPECT_LT((trace.iterations.back().p_W_proj - f.p_WF).norm(), 1e-12);
  EXPECT_LT(trace.iterations.front().p_W_proj.z(), 0.1) << "the first mean lies between the faces";
}

TEST(ProjectionTrace, FullCloudStartsFromEveryPoint) {
  const auto pipe = testing::make_full_cylinder(0.15, 0.8);
  const geometry::PointCloud cloud = pipe_cloud(*pipe);
  const DirectedProjector p(cloud, pipe->view_direction(), with(ProjectionMethod::dp_full));
  DirectedProjectionTrace trace;
  trace.iterations.resize(3);  // replaced, not appended to
  const Footpoint f = p.project(pipe->view_origin(), &trace);
  EXPECT_TRUE(trace.whole_cloud);
  EXPECT_EQ(trace.points.size(), cloud.size());
  EXPECT_EQ(static_cast<int>(trace.iterations.size()), f.iterations);
  for (const auto& it : trace.iterations) EXPECT_TRUE(std::isinf(it.distance_limit_m));
}

TEST(ProjectionTrace, FitHasNoneToGive) {
  const auto pipe = testing::make_full_cylinder(0.15, 0.8);
  const DirectedProjector p(pipe_cloud(*pipe), pipe->view_direction());
  DirectedProjectionTrace trace;
  try {
    (void)p.project(pipe->view_origin(), &trace);
    FAIL() << "a trace of fit must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("trace"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(p.project(pipe->view_origin(), nullptr).ok());
}

}  // namespace
}  // namespace vbic::planning
