// A whole curve cast onto clouds of an analytic half-cylinder: footpoints on the true surface,
// the fallback cloud filling exactly the primary's hole, and the same result on any number of
// threads as sample by sample.
#include "vbic/planning/curve_projection.hpp"

#include "support/synthetic_surfaces.hpp"
#include "vbic/planning/curve.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

namespace vbic::planning {
namespace {

struct HalfCylinderScene {
  std::unique_ptr<testing::Surface> surface = testing::make_half_cylinder(0.4, 1.0);
  CurvePlane plane = make_curve_plane(surface->view_origin(), surface->view_direction(), Eigen::Vector3d::UnitY());
  std::vector<CurveSample> samples = sample_by_count(*make_circle(0.6 * surface->safe_radius()), 120);
  geometry::PointCloud cloud = testing::sample_cloud(*surface, {20'000, 0.0005});
};

const HalfCylinderScene& scene() {
  static const HalfCylinderScene s;
  return s;
}

TEST(CurveProjection, LandsOnTheSurfaceAlongThePlanesDirection) {
  const HalfCylinderScene& s = scene();
  const DirectedProjector projector(s.cloud, s.plane.direction);
  const CurveProjection p = project_curve(s.samples, s.plane, projector);
  ASSERT_EQ(p.footpoints.size(), s.samples.size());
  EXPECT_EQ(p.from_fallback, 0);
  for (std::size_t k = 0; k < s.samples.size(); ++k) {
    EXPECT_EQ(p.theta[k], s.samples[k].theta);
    EXPECT_EQ(p.starts_W[k], s.plane.to_world(s.samples[k].xy));
    ASSERT_TRUE(p.footpoints[k].ok()) << "sample " << k;
    const auto hit = s.surface->intersect(p.starts_W[k], s.plane.direction);
    ASSERT_TRUE(hit.has_value());
    EXPECT_LT((p.footpoints[k].p_WF - (p.starts_W[k] + hit->t * s.plane.direction)).norm(), 2e-3) << "sample " << k;  // σ = 0.5 mm cloud
  }
}

TEST(CurveProjection, TheFallbackFillsOnlyThePrimarysHoleAndAnyThreadCountGivesTheSameFootpoints) {
  const HalfCylinderScene& s = scene();
  // The primary cloud with a hole 6 cm wide around the curve's rightmost point.
  const Eigen::Vector3d hole_W = s.plane.to_world(Eigen::Vector2d(0.6 * s.surface->safe_radius(), 0.0));
  geometry::PointCloud holed;
  for (const Eigen::Vector3d& p : s.cloud.points) {
    const Eigen::Vector3d off = p - hole_W;
    if ((off - off.dot(s.plane.direction) * s.plane.direction).norm() > 0.03) holed.points.push_back(p);
  }
  const DirectedProjector primary(holed, s.plane.direction);
  const DirectedProjector fallback(s.cloud, s.plane.direction);
  const CurveProjection alone = project_curve(s.samples, s.plane, primary);
  const CurveProjection filled = project_curve(s.samples, s.plane, primary, &fallback);
  int missed = 0;
  for (std::size_t k = 0; k < s.samples.size(); ++k) {
    if (alone.footpoints[k].ok()) {
      EXPECT_EQ(filled.footpoints[k].p_WF, alone.footpoints[k].p_WF) << "the primary's footpoint is kept";
    } else {
      ++missed;
      EXPECT_TRUE(filled.footpoints[k].ok()) << "sample " << k;
      EXPECT_EQ(filled.footpoints[k].p_WF, fallback.project(s.plane.to_world(s.samples[k].xy)).p_WF);
    }
  }
  EXPECT_GE(missed, 3) << "the hole must swallow some rays for the test to mean anything";
  EXPECT_EQ(filled.from_fallback, missed);
  for (const int threads : {2, 3, 7}) {
    const CurveProjection parallel = project_curve(s.samples, s.plane, primary, &fallback, threads);
    EXPECT_EQ(parallel.from_fallback, filled.from_fallback);
    for (std::size_t k = 0; k < s.samples.size(); ++k) {
      EXPECT_EQ(parallel.footpoints[k].status, filled.footpoints[k].status);
      EXPECT_EQ(parallel.footpoints[k].p_WF, filled.footpoints[k].p_WF);
      EXPECT_EQ(parallel.footpoints[k].n_WF, filled.footpoints[k].n_WF);
    }
  }
}

TEST(CurveProjection, RejectsBadThreadsDirectionsAndSamples) {
  const HalfCylinderScene& s = scene();
  const DirectedProjector projector(s.cloud, s.plane.direction);
  EXPECT_THROW((void)project_curve(s.samples, s.plane, projector, nullptr, 0), std::invalid_argument);
  EXPECT_THROW((void)project_curve(s.samples, s.plane, projector, nullptr, 257), std::invalid_argument);
  const DirectedProjector sideways(s.cloud, s.plane.e1);
  EXPECT_THROW((void)project_curve(s.samples, s.plane, sideways), std::invalid_argument);
  EXPECT_THROW((void)project_curve(s.samples, s.plane, projector, &sideways), std::invalid_argument);
  std::vector<CurveSample> bad = s.samples;
  bad[5].xy.x() = std::numeric_limits<double>::infinity();
  try {
    (void)project_curve(bad, s.plane, projector);
    FAIL() << "an infinite sample must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sample 5"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(project_curve({}, s.plane, projector).footpoints.empty());
}

TEST(CurveProjection, AnUncertainNormalIsTakenFromTheFallbackOnlyWhereItsIsSurer) {
  const HalfCylinderScene& s = scene();
  // The primary cloud sparse and rough (a third of the points, σ 1.5 mm) on the half of the
  // surface where the curve's right side falls: there its normals are unsure. The fallback is
  // the fine cloud.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.0015);
  const Eigen::Vector3d right_W = s.plane.to_world(Eigen::Vector2d(1.0, 0.0)) - s.plane.to_world(Eigen::Vector2d::Zero());
  const Eigen::Vector3d centre_W = s.plane.to_world(Eigen::Vector2d::Zero());
  geometry::PointCloud rough;
  for (std::size_t i = 0; i < s.cloud.points.size(); ++i) {
    const Eigen::Vector3d& p = s.cloud.points[i];
    if ((p - centre_W).dot(right_W) < 0) {
      rough.points.push_back(p);
    } else if (i % 3 == 0) {
      rough.points.push_back(p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    }
  }
  const DirectedProjector primary(rough, s.plane.direction);
  const DirectedProjector fallback(s.cloud, s.plane.direction);
  const CurveProjection unbounded = project_curve(s.samples, s.plane, primary, &fallback);
  const double bound_rad = 0.15 * std::acos(-1.0) / 180;  // the fine cloud's are below 0.1°
  const CurveProjection bounded = project_curve(s.samples, s.plane, primary, &fallback, 1, bound_rad);
  EXPECT_EQ(unbounded.surer_from_fallback, 0);
  EXPECT_GE(bounded.surer_from_fallback, 3) << "the rough patch must make some normals unsure for the test to mean anything";
  double error_before = 0.0, error_after = 0.0;
  int replaced = 0;
  for (std::size_t k = 0; k < s.samples.size(); ++k) {
    const Footpoint& a = unbounded.footpoints[k];
    const Footpoint& b = bounded.footpoints[k];
    ASSERT_TRUE(a.ok() && b.ok()) << k;
    if (!(a.normal_sigma_rad > bound_rad)) {
      EXPECT_EQ(b.p_WF, a.p_WF) << "a sure normal is kept, sample " << k;
      EXPECT_EQ(b.n_WF, a.n_WF) << k;
      continue;
    }
    if (b.n_WF == a.n_WF) continue;  // the fallback's was not surer
    ++replaced;
    EXPECT_LT(b.normal_sigma_rad, a.normal_sigma_rad) << k;
    EXPECT_EQ(b.p_WF, fallback.project(unbounded.starts_W[k]).p_WF) << k;
    const auto hit = s.surface->intersect(unbounded.starts_W[k], s.plane.direction);
    ASSERT_TRUE(hit.has_value());
    error_before += std::acos(std::min(1.0, a.n_WF.dot(hit->normal)));
    error_after += std::acos(std::min(1.0, b.n_WF.dot(hit->normal)));
  }
  EXPECT_EQ(replaced, bounded.surer_from_fallback);
  EXPECT_LT(error_after, 0.5 * error_before) << "the replaced normals must be truer, not only surer";
  int still = 0;
  for (const Footpoint& f : bounded.footpoints) still += f.normal_sigma_rad > bound_rad;
  EXPECT_EQ(bounded.uncertain, still);
  EXPECT_THROW((void)project_curve(s.samples, s.plane, primary, &fallback, 1, 0.0), std::invalid_argument);
  EXPECT_THROW((void)project_curve(s.samples, s.plane, primary, &fallback, 1, std::nan("")), std::invalid_argument);
}

}  // namespace
}  // namespace vbic::planning
