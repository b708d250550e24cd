// Directed projection against analytic surfaces with exact crossings and normals.
#include "vbic/planning/directed_projection.hpp"

#include "support/projection_metrics.hpp"
#include "support/synthetic_surfaces.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <string>
#include <numbers>
#include <random>
#include <string>

namespace vbic::planning {
namespace {

using testing::CloudOptions;
using testing::ProjectionMetrics;

geometry::PointCloud flat_grid(int n, double spacing) {
  geometry::PointCloud c;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) c.points.emplace_back((i - n / 2) * spacing, (j - n / 2) * spacing, 0.0);
  return c;
}

TEST(DirectedProjection, RejectsDegenerateInputs) {
  const geometry::PointCloud empty;
  EXPECT_THROW(DirectedProjector(empty, Eigen::Vector3d::UnitZ()), std::invalid_argument);
  geometry::PointCloud bad = flat_grid(10, 0.01);
  bad.points[17].y() = std::numeric_limits<double>::quiet_NaN();
  try {
    DirectedProjector p(bad, Eigen::Vector3d::UnitZ());
    FAIL() << "a NaN coordinate must be rejected";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("point 17"), std::string::npos) << e.what();
  }
  bad.points[17].y() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(DirectedProjector(bad, Eigen::Vector3d::UnitZ()), std::invalid_argument);
  const geometry::PointCloud good = flat_grid(10, 0.01);
  EXPECT_THROW(DirectedProjector(good, Eigen::Vector3d::Zero()), std::invalid_argument);
  EXPECT_THROW(DirectedProjector(good, Eigen::Vector3d(std::nan(""), 0, 1)), std::invalid_argument);
  ProjectionParams p;
  p.max_incidence_deg = 95;
  EXPECT_THROW(DirectedProjector(good, -Eigen::Vector3d::UnitZ(), p), std::invalid_argument);
  p = {};
  p.cylinder_radius_m = -1;
  EXPECT_THROW(DirectedProjector(good, -Eigen::Vector3d::UnitZ(), p), std::invalid_argument);
  DirectedProjector ok(good, -Eigen::Vector3d::UnitZ());
  EXPECT_THROW((void)ok.project(Eigen::Vector3d(0, std::nan(""), 1)), std::invalid_argument);
  const DirectedProjector moved = std::move(ok);
  EXPECT_THROW((void)ok.project(Eigen::Vector3d(0, 0, 1)), std::logic_error);  // NOLINT: use after move on purpose
  EXPECT_THROW((void)parse_projection_method("mls"), std::invalid_argument);
  EXPECT_EQ(parse_projection_method("dp-full"), ProjectionMethod::dp_full);
}

std::string message_of(const geometry::PointCloud& cloud, const ProjectionParams& params = {}) {
  try {
    const DirectedProjector p(cloud, -Eigen::Vector3d::UnitZ(), params);
    return {};
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
}

// A cloud of one or two points once crashed (the noise estimate took the median of an empty
// sample); any cloud with fewer points than a surface estimate rests on is refused by name.
TEST(DirectedProjection, RefusesCloudsTooSmallForASurface) {
  geometry::PointCloud c;
  for (int n = 1; n < 10; ++n) {
    c.points.emplace_back(0.01 * n, 0.003 * n * n, 0.0);
    const std::string m = message_of(c);
    EXPECT_NE(m.find("DirectedProjector: cloud: " + std::to_string(n) + " point(s), fewer than min_points = 10"),
              std::string::npos) << m;
  }
  // At the smallest size allowed, construction and projection are defined, whatever the status.
  ProjectionParams p;
  p.min_points = 3;
  for (int n = 3; n <= 12; ++n) {
    geometry::PointCloud small;
    for (int i = 0; i < n; ++i) small.points.emplace_back(0.01 * (i % 4), 0.01 * (i / 4), 0.0);
    for (const ProjectionMethod method : {ProjectionMethod::fit, ProjectionMethod::dp, ProjectionMethod::dp_full}) {
      p.method = method;
      const DirectedProjector projector(small, -Eigen::Vector3d::UnitZ(), p);
      EXPECT_TRUE(std::isfinite(projector.scale().median_spacing_m));
      EXPECT_TRUE(std::isfinite(projector.scale().noise_m));
      const Footpoint f = projector.project(Eigen::Vector3d(0.01, 0.0, 1.0));
      if (f.ok()) {
        EXPECT_TRUE(f.p_WF.allFinite());
      }
    }
  }
}

// Beyond ±1e6 m a coordinate is no position (a misread file's 1e308): refused with the point's
// index, before the index squares it.
TEST(DirectedProjection, RefusesCoordinatesBeyondTheBound) {
  for (const double big : {1.0e6 + 1, 1e154, 1e308, -1.7e308}) {
    geometry::PointCloud c = flat_grid(10, 0.01);
    c.points[42].x() = big;
    const std::string m = message_of(c);
    EXPECT_NE(m.find("DirectedProjector: cloud: point 42"), std::string::npos) << m;
    EXPECT_NE(m.find("expected |x|, |y|, |z| <= 1e+06 m"), std::string::npos) << m;
  }
  geometry::PointCloud c = flat_grid(10, 0.01);
  c.points[42].z() = geometry::kMaxCoordinate_m;  // the bound itself is allowed
  EXPECT_EQ(message_of(c), "");
}

TEST(DirectedProjection, DerivesScaleFromTheCloud) {
  const DirectedProjector p(flat_grid(100, 0.004), -Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(p.scale().median_spacing_m, 0.004, 1e-9);
  EXPECT_NEAR(p.params().cylinder_radius_m, 0.016, 1e-9);
}

// The noise is one sheet's scatter: on curved surfaces (curvature is not noise) and on a thin
// plate whose two faces, 2.5σ apart, make every neighbourhood look 1.6σ thick.
TEST(DirectedProjection, EstimatesTheNoiseOfOneSheet) {
  for (const auto& surface : testing::standard_surfaces()) {
    for (const double uniform : {0.0, 0.05}) {
      CloudOptions o;
      o.noise_sigma_m = 0.002;
      o.uniform_outlier_fraction = uniform;
      o.seed = 3;
      const DirectedProjector p(testing::sample_cloud(*surface, o), -Eigen::Vector3d::UnitZ());
      SCOPED_TRACE(surface->name() + (uniform > 0 ? " with 5 % uniform outliers" : ""));
      // A few strays in the window still flatten the thin plate's estimate less than fully.
      const double tolerance = surface->name() == "thin_plate" && uniform > 0 ? 0.15 : 0.05;
      EXPECT_NEAR(p.scale().noise_m, 0.002, tolerance * 0.002);
    }
  }
}

// Every method puts the footpoint on its own ray (eq. (1)) and orients the normal against it.
TEST(DirectedProjection, FootpointsLieOnTheirRaysWithNormalsFacingThem) {
  const auto surface = testing::make_half_cylinder(0.3, 0.8);
  CloudOptions o;
  o.points = 40000;
  o.noise_sigma_m = 0.001;
  const geometry::PointCloud cloud = testing::sample_cloud(*surface, o);
  const Eigen::Vector3d d = Eigen::Vector3d(0.2, -0.1, -1).normalized();
  for (ProjectionMethod method : {ProjectionMethod::fit, ProjectionMethod::dp}) {
    ProjectionParams params;
    params.method = method;
    const DirectedProjector projector(cloud, d, params);
    int ok = 0;
    for (int k = 0; k < 40; ++k) {
      const Eigen::Vector3d start(0.1 * std::cos(k * 0.3), 0.15 * std::sin(k * 0.7), 0.7);
      const Footpoint f = projector.project(start);
      if (!f.ok()) continue;
      ++ok;
      EXPECT_LT((f.p_WF - start).cross(d).norm(), 1e-12);
      EXPECT_NEAR((f.p_WF - start).dot(d), f.ray_parameter, 1e-12);
      EXPECT_LT(f.n_WF.dot(d), 0.0);
      EXPECT_NEAR(f.n_WF.norm(), 1.0, 1e-12);
    }
    EXPECT_GE(ok, 38) << to_string(method);
  }
}

TEST(DirectedProjection, ReportsWhyAFootpointIsMissing) {
  const auto board = testing::make_board(0.8, 0, 0.08);
  CloudOptions o;
  o.points = 60000;
  o.noise_sigma_m = 0.001;
  const DirectedProjector projector(testing::sample_cloud(*board, o), -Eigen::Vector3d::UnitZ());
  const FootpointStatus in_hole = projector.project(Eigen::Vector3d(0, 0, 0.5)).status;
  EXPECT_TRUE(in_hole == FootpointStatus::hole || in_hole == FootpointStatus::miss) << to_string(in_hole);
  // Near the rim the surface surrounds the ray but is not sampled where it crosses.
  EXPECT_EQ(projector.project(Eigen::Vector3d(0.06, 0, 0.5)).status, FootpointStatus::hole);
  const FootpointStatus beyond = projector.project(Eigen::Vector3d(0.45, 0, 0.5)).status;
  EXPECT_TRUE(beyond == FootpointStatus::miss || beyond == FootpointStatus::edge) << to_string(beyond);
  EXPECT_EQ(projector.project(Eigen::Vector3d(2, 2, 0.5)).status, FootpointStatus::miss);
  const Footpoint miss = projector.project(Eigen::Vector3d(2, 2, 0.5));
  EXPECT_TRUE(miss.p_WF.array().isNaN().all());
  EXPECT_EQ(projector.project(Eigen::Vector3d(0.2, 0.2, 0.5)).status, FootpointStatus::ok);

  // A ray 85° from the normal grazes the board.
  const Eigen::Vector3d d(std::sin(85 * std::numbers::pi / 180), 0, -std::cos(85 * std::numbers::pi / 180));
  const DirectedProjector grazing(testing::sample_cloud(*board, o), d);
  EXPECT_EQ(grazing.project(Eigen::Vector3d(0.2, 0.2, 0) - 0.05 * d).status, FootpointStatus::grazing);
  EXPECT_EQ(to_string(FootpointStatus::too_few_points), "too_few_points");
}

// Near a closed surface's silhouette the selection cylinder's run of points goes on through the
// silhouette to the far side (the noise bridges the gap there): a ray well inside the grazing
// threshold must still find the near side, and a ray beyond it must not come back ok.
TEST(DirectedProjection, FindsTheNearSideOfASphereUpToTheGrazingThreshold) {
  const auto sphere = testing::make_sphere(0.25);
  CloudOptions o;
  o.points = 100000;
  o.noise_sigma_m = 0.002;
  o.seed = 5;
  const DirectedProjector projector(testing::sample_cloud(*sphere, o), -Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d d = -Eigen::Vector3d::UnitZ();
  for (const double incidence_deg : {60.0, 68.0, 72.0, 75.0, 86.0}) {
    for (int k = 0; k < 8; ++k) {
      const double a = 2 * std::numbers::pi * (k + 0.5) / 8;
      const double rho = 0.25 * std::sin(incidence_deg * std::numbers::pi / 180);
      const Eigen::Vector3d s(rho * std::cos(a), rho * std::sin(a), 0.55);
      const Footpoint f = projector.project(s);
      SCOPED_TRACE(::testing::Message() << incidence_deg << " deg, azimuth " << k);
      if (incidence_deg > 80) {
        EXPECT_FALSE(f.ok());
        continue;
      }
      ASSERT_TRUE(f.ok()) << to_string(f.status);
      const auto hit = sphere->intersect(s, d);
      // The error along the ray is the error across the surface over cos(incidence).
      EXPECT_LT(std::abs(f.ray_parameter - hit->t) * std::cos(incidence_deg * std::numbers::pi / 180), 1e-3);
      EXPECT_LT(std::acos(std::min(1.0, f.n_WF.dot(hit->normal))) * 180 / std::numbers::pi, 3.0);
    }
  }
}

// The paper's iteration converges even beside the cloud (it keeps the nearest points); such
// a footpoint must be reported as a miss, not as a point in empty space.
TEST(DirectedProjection, PapersMethodsReportMissesBesideTheCloud) {
  const geometry::PointCloud plane = flat_grid(60, 0.005);
  for (ProjectionMethod method : {ProjectionMethod::dp, ProjectionMethod::dp_full}) {
    ProjectionParams params;
    params.method = method;
    const DirectedProjector p(plane, -Eigen::Vector3d::UnitZ(), params);
    EXPECT_FALSE(p.project(Eigen::Vector3d(2, 2, 1)).ok()) << to_string(method);
    EXPECT_TRUE(p.project(Eigen::Vector3d(0.01, 0.02, 1)).ok()) << to_string(method);
  }
}

// Algorithm 1's cuts (eq. (6) and the back-side distance cut) must never empty the working set:
// on a plane, densely sampled and without outliers, every ray that hits it is ok, for the
// paper's method as for the full-cloud original (398 of 441 were, when the cuts could).
TEST(DirectedProjection, PapersDpFindsEveryRayOnAPlane) {
  const auto plane = testing::make_board(0.8, 0);
  CloudOptions o;
  o.noise_sigma_m = 0.002;
  o.seed = 7;
  const geometry::PointCloud cloud = testing::sample_cloud(*plane, o);
  ProjectionParams params;
  params.method = ProjectionMethod::dp;
  const ProjectionMetrics m = testing::measure_projection(*plane, cloud, params, {21, 0, true});
  std::string statuses;
  for (const auto& [status, count] : m.status_counts) statuses += status + "=" + std::to_string(count) + " ";
  ASSERT_EQ(m.hitting_rays, 441);
  EXPECT_EQ(m.hitting_ok, m.hitting_rays) << statuses;
  EXPECT_EQ(m.missing_ok, 0);
  EXPECT_EQ(m.back_side, 0);
}

// The paper's method must average the noise, not follow one point: its footpoint is the mean
// of a working set of at least min_points, so on a noisy plane its error along the ray is at
// most the standard error of such a mean, σ/√min_points (σ = 2 mm: 0.63 mm). With ε at 10⁻³
// of the spacing and no floor on the set, the set was cut down to one point (RMS 1.37 mm on
// the accuracy sweep's plane).
TEST(DirectedProjection, PapersDpAveragesTheNoise) {
  const auto plane = testing::make_board(0.8, 0);
  const double sigma = 0.002;
  CloudOptions o;
  o.noise_sigma_m = sigma;
  o.seed = 11;
  ProjectionParams params;
  params.method = ProjectionMethod::dp;
  const DirectedProjector projector(testing::sample_cloud(*plane, o), plane->view_direction(), params);
  const Eigen::Vector3d d = plane->view_direction().normalized();
  const Eigen::Vector3d e1 = d.unitOrthogonal(), e2 = d.cross(e1);
  const double extent = plane->safe_radius();
  double sum_sq = 0;
  int n = 0;
  for (int i = 0; i < 15; ++i) {
    for (int j = 0; j < 15; ++j) {
      const Eigen::Vector3d s = plane->view_origin() + extent * ((i - 7) / 7.0 * e1 + (j - 7) / 7.0 * e2);
      const auto hit = plane->intersect(s, d);
      ASSERT_TRUE(hit.has_value());
      const Footpoint f = projector.project(s);
      SCOPED_TRACE(::testing::Message() << "ray " << i << ", " << j);
      ASSERT_TRUE(f.ok()) << to_string(f.status);
      EXPECT_GE(f.points_used, params.min_points);
      sum_sq += (f.ray_parameter - hit->t) * (f.ray_parameter - hit->t);
      ++n;
    }
  }
  EXPECT_LT(std::sqrt(sum_sq / n), sigma / std::sqrt(static_cast<double>(params.min_points)));
}

// Two projectors on the same cloud give bit-identical footpoints, for every method. The rays
// lie well inside the saddle, so each must succeed: two runs that fail alike prove nothing.
TEST(DirectedProjection, IsDeterministic) {
  const auto surface = testing::make_saddle(0.8, 0.6);
  CloudOptions o;
  o.points = 30000;
  o.noise_sigma_m = 0.002;
  o.uniform_outlier_fraction = 0.02;
  const geometry::PointCloud cloud = testing::sample_cloud(*surface, o);
  for (ProjectionMethod method : {ProjectionMethod::fit, ProjectionMethod::dp, ProjectionMethod::dp_full}) {
    ProjectionParams params;
    params.method = method;
    const DirectedProjector a(cloud, -Eigen::Vector3d::UnitZ(), params);
    const DirectedProjector b(cloud, -Eigen::Vector3d::UnitZ(), params);
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector3d s(0.01 * k - 0.1, 0.005 * k, 0.5);
      const Footpoint fa = a.project(s), fb = b.project(s);
      SCOPED_TRACE(::testing::Message() << to_string(method) << ", ray " << k);
      ASSERT_TRUE(fa.ok()) << to_string(fa.status);
      ASSERT_TRUE(fb.ok()) << to_string(fb.status);
      EXPECT_EQ(fa.p_WF, fb.p_WF);
      EXPECT_EQ(fa.n_WF, fb.n_WF);
      EXPECT_EQ(fa.iterations, fb.iterations);
    }
  }
}

// The floors at σ = 2 mm and >= 100 k points, on every analytic surface and under
// non-uniform density and outliers; the default must also beat the paper's DP.
struct Condition {
  const char* name;
  double gradient, uniform, clustered;
};
class DenseAccuracy : public ::testing::TestWithParam<Condition> {};

// The floors hold on every surface and condition, the thin plate (faces 2.5σ apart)
// and clusters of outliers in front included. Where the default does better than the floors
// (every single-sheet surface without clusters of outliers: the clean-sheet fit takes nearly
// every ray there), its measured level is pinned, with a margin.
struct Floors {
  double rms_m = 0.6e-3, normal_mean_deg = 1.5, normal_max_deg = 6.0, ok_fraction = 0.99;
  int back_side = 0;
};
Floors floors_for(const std::string& surface, const std::string& condition) {
  Floors f;
  if (surface != "thin_plate" && condition != "clustered_outliers") {
    f.rms_m = 0.4e-3;
    f.normal_mean_deg = 0.6;
    f.normal_max_deg = 3.0;
  }
  return f;
}

TEST_P(DenseAccuracy, MeetsTheFloorsOnEverySurface) {
  const Condition c = GetParam();
  for (const auto& surface : testing::standard_surfaces()) {
    CloudOptions o;
    o.points = 100000;
    o.noise_sigma_m = 0.002;
    o.density_gradient = c.gradient;
    o.uniform_outlier_fraction = c.uniform;
    o.clustered_outlier_fraction = c.clustered;
    o.seed = 11;
    const geometry::PointCloud cloud = testing::sample_cloud(*surface, o);
    const ProjectionMetrics m = testing::measure_projection(*surface, cloud, ProjectionParams{}, {15, 0, true});
    const Floors f = floors_for(surface->name(), c.name);
    SCOPED_TRACE(surface->name() + " / " + c.name);
    EXPECT_LE(m.rms_along_ray_m, f.rms_m);
    EXPECT_LE(m.normal_mean_deg, f.normal_mean_deg);
    EXPECT_LE(m.normal_max_deg, f.normal_max_deg);
    EXPECT_GE(m.ok_fraction(), f.ok_fraction) << m.hitting_ok << "/" << m.hitting_rays;
    EXPECT_EQ(m.missing_ok, 0) << "rays that cross no surface reported ok";
    EXPECT_LE(m.back_side, f.back_side);
  }
}

INSTANTIATE_TEST_SUITE_P(Conditions, DenseAccuracy,
                         ::testing::Values(Condition{"uniform", 1, 0, 0}, Condition{"gradient10x", 10, 0, 0},
                                           Condition{"uniform_outliers", 1, 0.05, 0},
                                           Condition{"clustered_outliers", 1, 0, 0.05}),
                         [](const ::testing::TestParamInfo<Condition>& condition) { return std::string(condition.param.name); });

TEST(DirectedProjection, BeatsThePapersDpOnDenseClouds) {
  for (const auto& surface : testing::standard_surfaces()) {
    if (surface->name() == "thin_plate") continue;  // DP averages both faces there
    CloudOptions o;
    o.noise_sigma_m = 0.002;
    const geometry::PointCloud cloud = testing::sample_cloud(*surface, o);
    ProjectionParams dp;
    dp.method = ProjectionMethod::dp;
    const auto fit = testing::measure_projection(*surface, cloud, ProjectionParams{}, {11, 0, false});
    const auto paper = testing::measure_projection(*surface, cloud, dp, {11, 0, false});
    SCOPED_TRACE(surface->name());
    EXPECT_LT(fit.rms_along_ray_m, paper.rms_along_ray_m);
    EXPECT_LT(fit.normal_mean_deg, paper.normal_mean_deg);
  }
}

// The same surface points with and without 5 % outliers added, on every analytic surface:
// the footpoints and normals move little, and few rays are lost.
TEST(DirectedProjection, ChangesLittleWhenOutliersAreAdded) {
  for (const auto& surface : testing::standard_surfaces()) {
    CloudOptions o;
    o.noise_sigma_m = 0.002;
    const geometry::PointCloud clean = testing::sample_cloud(*surface, o);
    const Eigen::Vector3d d = surface->view_direction().normalized();
    const Eigen::Vector3d e1 = d.unitOrthogonal(), e2 = d.cross(e1);
    for (const bool clustered : {false, true}) {
      CloudOptions with = o;
      (clustered ? with.clustered_outlier_fraction : with.uniform_outlier_fraction) = 0.05;
      const geometry::PointCloud noisy_source = testing::sample_cloud(*surface, with);
      geometry::PointCloud noisy = clean;  // the same surface points plus 5 % outliers
      const std::size_t extra = noisy_source.size() - static_cast<std::size_t>(0.95 * static_cast<double>(noisy_source.size()));
      noisy.points.insert(noisy.points.end(), noisy_source.points.end() - static_cast<std::ptrdiff_t>(extra),
                          noisy_source.points.end());
      const DirectedProjector a(clean, d), b(noisy, d);
      double sum_sq = 0, sum_angle = 0;
      int n = 0, lost = 0;
      for (int i = -6; i <= 6; ++i) {
        for (int j = -6; j <= 6; ++j) {
          const double h = surface->safe_radius() / 6;
          const Eigen::Vector3d s = surface->view_origin() + i * h * e1 + j * h * e2;
          const Footpoint fa = a.project(s), fb = b.project(s);
          if (!fa.ok()) continue;
          if (!fb.ok()) { ++lost; continue; }
          sum_sq += (fa.p_WF - fb.p_WF).squaredNorm();
          sum_angle += std::acos(std::min(1.0, fa.n_WF.dot(fb.n_WF))) * 180 / std::numbers::pi;
          ++n;
        }
      }
      SCOPED_TRACE(surface->name() + (clustered ? ", clustered" : ", uniform"));
      ASSERT_GT(n, 100);
      EXPECT_LE(lost, 2);
      EXPECT_LT(std::sqrt(sum_sq / n), 0.3e-3);
      EXPECT_LT(sum_angle / n, 0.5);
    }
  }
}

// A feature map is sparse: 2-10 k points over the target. The planner must still work there.
TEST(DirectedProjection, WorksOnSparseFeatureMapLikeClouds) {
  for (const std::size_t points : {3000u, 8000u}) {
    const auto surface = testing::make_half_cylinder(0.3, 0.8);
    CloudOptions o;
    o.points = points;
    o.noise_sigma_m = 0.002;
    o.uniform_outlier_fraction = 0.01;
    const auto m = testing::measure_projection(*surface, testing::sample_cloud(*surface, o), ProjectionParams{}, {11, 0, true});
    SCOPED_TRACE(points);
    EXPECT_GE(m.ok_fraction(), 0.95);
    EXPECT_EQ(m.missing_ok, 0);
    EXPECT_LE(m.rms_along_ray_m, 1.5e-3);
    EXPECT_LE(m.normal_mean_deg, 3.0);
  }
}

// Issue 18: a thin plate (faces 5 mm apart) seen from one side, at every noise level from
// far below the gap to 2/5 of it: the front face wins on every ray, none fails to settle.
// Another seed and grid than the sweep (tools/planner_accuracy hard).
TEST(DirectedProjection, FrontFaceOfAThinPlateWinsAtEveryNoiseLevel) {
  const auto surface = testing::make_thin_plate(0.8, 0.005);
  for (const double sigma : {0.25e-3, 0.5e-3, 1e-3, 2e-3}) {
    CloudOptions o;
    o.noise_sigma_m = sigma;
    o.seed = 13;
    const auto m = testing::measure_projection(*surface, testing::sample_cloud(*surface, o), ProjectionParams{}, {15, 0, true});
    SCOPED_TRACE(sigma);
    EXPECT_EQ(m.hitting_ok, m.hitting_rays);
    EXPECT_EQ(m.back_side, 0);
    EXPECT_EQ(m.missing_ok, 0);
    // Half the gap is where a far-face footpoint would start; the floor is far below it.
    EXPECT_LE(m.max_along_ray_m, 2.5e-3);
    EXPECT_LE(m.rms_along_ray_m, 0.5e-3);
    EXPECT_LE(m.normal_mean_deg, 1.5);
  }
}

// A front face sampled far more sparsely than the face behind it (a closed target scanned from
// one side, a sparse feature map before a dense wall): rays that pass between its points must
// not land on the far face as if nothing were in front. They cross a surface not sampled where
// they cross: a hole (the mission looks closer). Without the front face, the same rays land on
// the far one. Found on a pipe at 20 k points (tools/paper_projection fig4 --quick): one ray of
// 60 on its back face, 289 mm off, reported ok.
TEST(DirectedProjection, AFarFaceSeenThroughASparseFrontFaceIsAHole) {
  geometry::PointCloud back, both;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 5e-4);
  for (int i = -60; i <= 60; ++i) {
    for (int j = -60; j <= 60; ++j) back.points.emplace_back(0.005 * i, 0.005 * j, -0.3 + noise(rng));
  }
  both = back;
  for (int i = -10; i <= 10; ++i) {
    for (int j = -10; j <= 10; ++j) both.points.emplace_back(0.03 * i, 0.03 * j, noise(rng));
  }
  const Eigen::Vector3d down(0, 0, -1);
  const DirectedProjector behind_only(back, down), with_front(both, down);
  int holes = 0, rays = 0;
  for (const double x : {0.015, 0.045, -0.075}) {
    for (const double y : {0.015, -0.045, 0.105}) {
      const Eigen::Vector3d start(x, y, 1.0);
      const Footpoint far = behind_only.project(start);
      ASSERT_TRUE(far.ok());
      EXPECT_NEAR(far.p_WF.z(), -0.3, 2e-3);
      const Footpoint f = with_front.project(start);
      ++rays;
      if (f.ok()) {
        EXPECT_NEAR(f.p_WF.z(), 0.0, 5e-3) << "a footpoint, if any, on the front face: " << x << ", " << y;
      } else {
        ++holes;
        EXPECT_EQ(f.status, FootpointStatus::hole) << x << ", " << y;
      }
    }
  }
  EXPECT_GT(holes, 0) << "the rays between the front points must meet the check for the test to mean anything";
  EXPECT_EQ(rays, 9);
}

// Issue 18: sharp curvature (crests of radius 5 cm, the normal swinging ±40°) at moderate
// noise: the neighbourhood stays inside the curvature, so the normals stay within the floor.
TEST(DirectedProjection, FollowsSharpCurvature) {
  for (const double radius : {0.03, 0.05}) {
    const auto surface = testing::make_ridges(0.4, radius, 40);
    CloudOptions o;
    o.noise_sigma_m = 0.5e-3;
    o.seed = 13;
    const auto m = testing::measure_projection(*surface, testing::sample_cloud(*surface, o), ProjectionParams{}, {15, 0, true});
    SCOPED_TRACE(radius);
    EXPECT_EQ(m.hitting_ok, m.hitting_rays);
    EXPECT_LE(m.rms_along_ray_m, 0.5e-3);
    EXPECT_LE(m.normal_mean_deg, 1.5);
  }
}

// The normal's reported standard deviation predicts its error from noise: on a plane (no
// curvature bias) the RMS error per tangent axis is within a factor 1.5 of the mean reported
// value, at two noise levels four times apart.
TEST(DirectedProjection, ReportsTheNormalsUncertainty) {
  const auto surface = testing::make_board(0.8, 30);
  for (const double sigma : {0.5e-3, 2e-3}) {
    CloudOptions o;
    o.noise_sigma_m = sigma;
    o.seed = 17;
    const auto m = testing::measure_projection(*surface, testing::sample_cloud(*surface, o), ProjectionParams{}, {15, 0, false});
    SCOPED_TRACE(sigma);
    ASSERT_GT(m.normal_sigma_mean_deg, 0);
    EXPECT_LE(m.normal_err_axis_rms_deg, 1.5 * m.normal_sigma_mean_deg);
    EXPECT_GE(m.normal_err_axis_rms_deg, m.normal_sigma_mean_deg / 1.5);
  }
}

TEST(DirectedProjection, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const geometry::PointCloud good = flat_grid(20, 0.01);
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  const auto cloud_with = [&](Eigen::Vector3d p) {
    geometry::PointCloud c = good;
    c.points[33] = p;
    return c;
  };
  const auto params_with = [](auto change) {
    ProjectionParams p;
    change(p);
    return p;
  };
  const auto make = [&](const geometry::PointCloud& c, const Eigen::Vector3d& d, const ProjectionParams& p = {}) {
    return [=] { DirectedProjector projector(c, d, p); };
  };
  const DirectedProjector projector(good, down);
  vbic::testing::expect_all_rejected({
      {"empty cloud", make(geometry::PointCloud{}, down), "empty"},
      {"NaN point", make(cloud_with({kNaN, 0, 0}), down), "point 33"},
      {"inf point", make(cloud_with({0, kInf, 0}), down), "point 33"},
      {"1e300 point", make(cloud_with({0, 0, kHuge}), down), "point 33"},
      {"too few points", make(flat_grid(3, 0.01), down), "min_points"},
      {"direction zero", make(good, Eigen::Vector3d::Zero()), "direction"},
      {"direction NaN", make(good, {0, kNaN, -1}), "direction"},
      {"direction inf", make(good, {0, 0, -kInf}), "direction"},
      {"direction 1e300 (its norm overflows)", make(good, {0, 0, -kHuge}), "direction"},
      {"cylinder NaN", make(good, down, params_with([](auto& p) { p.cylinder_radius_m = kNaN; })), "cylinder_radius_m"},
      {"cylinder inf", make(good, down, params_with([](auto& p) { p.cylinder_radius_m = kInf; })), "cylinder_radius_m"},
      {"tolerance -1", make(good, down, params_with([](auto& p) { p.tolerance_m = -1; })), "tolerance_m"},
      {"behind NaN", make(good, down, params_with([](auto& p) { p.behind_plane_m = kNaN; })), "behind_plane_m"},
      {"iterations 0", make(good, down, params_with([](auto& p) { p.max_iterations = 0; })), "max_iterations"},
      {"iterations 2^31-1", make(good, down, params_with([](auto& p) { p.max_iterations = 2147483647; })), "max_iterations"},
      {"min_points 2", make(good, down, params_with([](auto& p) { p.min_points = 2; })), "min_points"},
      {"incidence NaN", make(good, down, params_with([](auto& p) { p.max_incidence_deg = kNaN; })), "max_incidence_deg"},
      {"neighbourhood 0", make(good, down, params_with([](auto& p) { p.neighbourhood_points = 0; })), "neighbourhood_points"},
      {"normal noise inf", make(good, down, params_with([](auto& p) { p.target_normal_noise_deg = kInf; })), "target_normal_noise_deg"},
      {"normal neighbours -1", make(good, down, params_with([](auto& p) { p.normal_neighbours = -1; })), "normal_neighbours"},
      {"project NaN", [&] { (void)projector.project(Eigen::Vector3d(kNaN, 0, 1)); }, "finite"},
      {"project inf", [&] { (void)projector.project(Eigen::Vector3d(0, 0, kInf)); }, "finite"},
      {"project a list with a NaN", [&] { (void)projector.project(std::vector<Eigen::Vector3d>{{0, 0, 1}, {0, kNaN, 1}}); }, "finite"},
      {"unknown method", [] { (void)parse_projection_method(""); }, "method"},
  });
  // Far (finite) ray starts are answered, not rejected: beside the cloud a miss, above it a hit.
  EXPECT_EQ(projector.project(Eigen::Vector3d(kHuge, 0, 1)).status, FootpointStatus::miss);
  EXPECT_TRUE(projector.project(Eigen::Vector3d(0.001, 0.002, 1e12)).ok());
  EXPECT_TRUE(projector.project(std::vector<Eigen::Vector3d>{}).empty());
  // Huge (finite) parameters cost no more than the cloud: they are clamped by what it holds.
  for (const ProjectionParams& p : {params_with([](auto& q) { q.neighbourhood_points = 2147483647; }),
                                    params_with([](auto& q) { q.cylinder_radius_m = kHuge; }),
                                    params_with([](auto& q) { q.tolerance_m = kHuge; })}) {
    const Footpoint f = DirectedProjector(good, down, p).project(Eigen::Vector3d(0.001, 0.002, 1));
    EXPECT_TRUE(!f.ok() || f.p_WF.allFinite());
  }
}

}  // namespace
}  // namespace vbic::planning
