// Gap bridging and hole look points against a known surface: rays straight down onto a tilted
// plane, whose true depth along each ray is known in closed form.
#include "vbic/planning/footpoint_gaps.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cmath>
#include <stdexcept>

namespace vbic::planning {
namespace {

// The plane z = 0.2 x, seen by rays from z = 1 going down (-z), starts along x every 1 cm.
struct TiltedPlaneRays {
  std::vector<Eigen::Vector3d> starts;
  std::vector<Footpoint> footpoints;
  Eigen::Vector3d direction = Eigen::Vector3d(0, 0, -2);  // any length
  Eigen::Vector3d normal = Eigen::Vector3d(-0.2, 0, 1).normalized();

  explicit TiltedPlaneRays(int n) {
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d start(0.01 * k, 0.003 * k, 1.0);
      starts.push_back(start);
      Footpoint f;
      f.status = FootpointStatus::ok;
      f.p_WF = on_plane(start);
      f.n_WF = normal;
      f.ray_parameter = start.z() - f.p_WF.z();
      f.points_used = 30;
      footpoints.push_back(f);
    }
  }
  static Eigen::Vector3d on_plane(const Eigen::Vector3d& start) { return {start.x(), start.y(), 0.2 * start.x()}; }
  void fail(int from, int to, FootpointStatus why) {
    for (int k = from; k < to; ++k) footpoints[static_cast<std::size_t>(k)] = Footpoint{why};
  }
};

TEST(BridgeGaps, AShortRunOnAPlaneIsFilledOnThePlaneAndOnItsRays) {
  TiltedPlaneRays rays(20);
  rays.fail(5, 9, FootpointStatus::hole);  // 4 samples: neighbours 5 cm apart
  EXPECT_EQ(bridge_gaps(rays.starts, rays.direction, rays.footpoints, 0.06), 4);
  for (int k = 5; k < 9; ++k) {
    const Footpoint& f = rays.footpoints[static_cast<std::size_t>(k)];
    ASSERT_TRUE(f.ok()) << k;
    // Linear interpolation is exact on a plane sampled evenly along a line.
    EXPECT_LT((f.p_WF - TiltedPlaneRays::on_plane(rays.starts[static_cast<std::size_t>(k)])).norm(), 1e-12) << k;
    EXPECT_LT((f.n_WF - rays.normal).norm(), 1e-12) << k;
    // On its own ray (eq. (1)): p = start + t d̂.
    EXPECT_NEAR(f.ray_parameter, 1.0 - f.p_WF.z(), 1e-12);
    EXPECT_EQ(f.points_used, 0);
  }
}

TEST(BridgeGaps, LongRunsRunsAtTheEndsAndAZeroGapStayFailed) {
  TiltedPlaneRays rays(20);
  rays.fail(0, 2, FootpointStatus::miss);    // at the start: no neighbour before
  rays.fail(6, 12, FootpointStatus::hole);   // neighbours 7 cm apart
  rays.fail(17, 20, FootpointStatus::edge);  // at the end
  std::vector<Footpoint> unchanged = rays.footpoints;
  EXPECT_EQ(bridge_gaps(rays.starts, rays.direction, rays.footpoints, 0.0), 0);
  EXPECT_EQ(bridge_gaps(rays.starts, rays.direction, rays.footpoints, 0.06), 0);
  for (std::size_t k = 0; k < unchanged.size(); ++k) EXPECT_EQ(rays.footpoints[k].status, unchanged[k].status) << k;
  EXPECT_EQ(bridge_gaps(rays.starts, rays.direction, rays.footpoints, 0.08), 6);  // now the middle one fits
  EXPECT_FALSE(rays.footpoints[0].ok());
  EXPECT_FALSE(rays.footpoints[19].ok());
}

TEST(BridgeGaps, RejectsBadInputNamingIt) {
  TiltedPlaneRays rays(5);
  auto starts = rays.starts;
  starts.pop_back();
  EXPECT_THROW(bridge_gaps(starts, rays.direction, rays.footpoints, 0.1), std::invalid_argument);
  EXPECT_THROW(bridge_gaps(rays.starts, Eigen::Vector3d::Zero(), rays.footpoints, 0.1), std::invalid_argument);
  EXPECT_THROW(bridge_gaps(rays.starts, rays.direction, rays.footpoints, -1.0), std::invalid_argument);
  EXPECT_THROW(bridge_gaps(rays.starts, rays.direction, rays.footpoints, NAN), std::invalid_argument);
  rays.footpoints[2].p_WF.x() = INFINITY;
  try {
    (void)bridge_gaps(rays.starts, rays.direction, rays.footpoints, 0.1);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("footpoint 2"), std::string::npos) << e.what();
  }
}

TEST(HoleLookPoints, OnePointPerHoleOnItsMiddleRayAtTheSurface) {
  TiltedPlaneRays rays(30);
  rays.fail(4, 7, FootpointStatus::hole);
  rays.fail(15, 16, FootpointStatus::miss);
  rays.fail(26, 30, FootpointStatus::miss);  // at the end: one neighbour is enough
  const std::vector<Eigen::Vector3d> points = hole_look_points(rays.starts, rays.direction, rays.footpoints, 3);
  ASSERT_EQ(points.size(), 3u);
  // Middle rays 5, 15 and 28. Between two neighbours centred on the run, the mean depth is
  // exact on a plane; a run at the path's end takes its one neighbour's (ray 25's) depth.
  const int middle[] = {5, 15, 28};
  const double expected_z[] = {TiltedPlaneRays::on_plane(rays.starts[5]).z(), TiltedPlaneRays::on_plane(rays.starts[15]).z(),
                               TiltedPlaneRays::on_plane(rays.starts[25]).z()};
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d& start = rays.starts[static_cast<std::size_t>(middle[i])];
    EXPECT_NEAR(points[i].x(), start.x(), 1e-12) << i;  // on the middle ray
    EXPECT_NEAR(points[i].y(), start.y(), 1e-12) << i;
    EXPECT_NEAR(points[i].z(), expected_z[i], 1e-12) << i;
  }
}

TEST(HoleLookPoints, AnEdgeWithTheSurfaceOnBothSidesIsAHoleInTheCloud) {
  TiltedPlaneRays rays(20);
  rays.fail(8, 9, FootpointStatus::edge);
  rays.fail(9, 11, FootpointStatus::hole);
  rays.fail(11, 12, FootpointStatus::edge);
  const std::vector<Eigen::Vector3d> points = hole_look_points(rays.starts, rays.direction, rays.footpoints, 3);
  ASSERT_EQ(points.size(), 1u);
  EXPECT_LT((points[0] - TiltedPlaneRays::on_plane(rays.starts[10])).norm(), 0.2 * 0.01 + 1e-12);  // ray 10, neighbours 7 and 12
}

TEST(HoleLookPoints, NothingWorthALookGivesNoPoints) {
  TiltedPlaneRays all_ok(10);
  EXPECT_TRUE(hole_look_points(all_ok.starts, all_ok.direction, all_ok.footpoints, 3).empty());

  TiltedPlaneRays with_edge(20);
  with_edge.fail(3, 5, FootpointStatus::hole);
  with_edge.fail(10, 11, FootpointStatus::grazing);  // looking again does not change a grazing ray
  EXPECT_TRUE(hole_look_points(with_edge.starts, with_edge.direction, with_edge.footpoints, 3).empty());

  TiltedPlaneRays edge_at_end(20);
  edge_at_end.fail(3, 5, FootpointStatus::hole);
  edge_at_end.fail(16, 20, FootpointStatus::edge);  // the curve runs off the target
  EXPECT_TRUE(hole_look_points(edge_at_end.starts, edge_at_end.direction, edge_at_end.footpoints, 3).empty());

  TiltedPlaneRays scattered(40);
  for (int k = 2; k < 40; k += 8) scattered.fail(k, k + 1, FootpointStatus::miss);  // 5 runs
  EXPECT_TRUE(hole_look_points(scattered.starts, scattered.direction, scattered.footpoints, 3).empty());
  EXPECT_EQ(hole_look_points(scattered.starts, scattered.direction, scattered.footpoints, 5).size(), 5u);

  TiltedPlaneRays none_ok(6);
  none_ok.fail(0, 6, FootpointStatus::miss);  // a curve beside the target
  EXPECT_TRUE(hole_look_points(none_ok.starts, none_ok.direction, none_ok.footpoints, 3).empty());
  EXPECT_THROW((void)hole_look_points(none_ok.starts, none_ok.direction, none_ok.footpoints, 0), std::invalid_argument);
}

TEST(FootpointGaps, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const TiltedPlaneRays rays(6);
  const auto bridge = [&](auto change, double gap = 0.05) {
    return [=] {
      TiltedPlaneRays r = rays;
      change(r);
      (void)bridge_gaps(r.starts, r.direction, r.footpoints, gap);
    };
  };
  const auto look = [&](auto change, int runs = 3) {
    return [=] {
      TiltedPlaneRays r = rays;
      change(r);
      (void)hole_look_points(r.starts, r.direction, r.footpoints, runs);
    };
  };
  const auto same = [](TiltedPlaneRays&) {};
  vbic::testing::expect_all_rejected({
      {"sizes differ", bridge([](auto& r) { r.starts.pop_back(); }), "ray starts for"},
      {"direction zero", bridge([](auto& r) { r.direction.setZero(); }), "direction"},
      {"direction NaN", bridge([&](auto& r) { r.direction.x() = kNaN; }), "direction"},
      {"direction 1e300 (its norm overflows)", bridge([&](auto& r) { r.direction.z() = -kHuge; }), "direction"},
      {"start NaN", bridge([&](auto& r) { r.starts[2].y() = kNaN; }), "ray start 2"},
      {"start inf", bridge([&](auto& r) { r.starts[4].x() = kInf; }), "ray start 4"},
      {"ok footpoint NaN", bridge([&](auto& r) { r.footpoints[3].p_WF.z() = kNaN; }), "footpoint 3"},
      {"gap NaN", bridge(same, kNaN), "max_gap_m"},
      {"gap inf", bridge(same, kInf), "max_gap_m"},
      {"gap -1", bridge(same, -1.0), "max_gap_m"},
      {"look: sizes differ", look([](auto& r) { r.footpoints.pop_back(); }), "ray starts for"},
      {"look: direction 1e300", look([&](auto& r) { r.direction.y() = kHuge; }), "direction"},
      {"look: start NaN", look([&](auto& r) { r.starts[0].z() = kNaN; }), "ray start 0"},
      {"look: 0 runs", look(same, 0), "max_runs"},
      {"look: -1 runs", look(same, -1), "max_runs"},
  });
  std::vector<Footpoint> none;
  EXPECT_EQ(bridge_gaps({}, rays.direction, none, 1.0), 0);  // an empty path: nothing to fill
  EXPECT_TRUE(hole_look_points({}, rays.direction, none, 1).empty());
}

TEST(UncertainLookPoints, TheMiddleOfEachUncertainRunTheSurestLeftOut) {
  TiltedPlaneRays rays(30);
  const double deg = std::acos(-1.0) / 180;
  for (Footpoint& f : rays.footpoints) f.normal_sigma_rad = 0.5 * deg;
  const auto set = [&](int from, int to, double sigma_deg) {
    for (int k = from; k < to; ++k) rays.footpoints[static_cast<std::size_t>(k)].normal_sigma_rad = sigma_deg * deg;
  };
  set(2, 5, 3.0);    // middle 3
  set(10, 11, 6.0);  // middle 10
  set(20, 27, 4.0);  // middle 23
  rays.footpoints[15].normal_sigma_rad = std::nan("");  // no σ (dp): not uncertain
  rays.fail(17, 18, FootpointStatus::hole);             // not ok: a hole's business, not this
  const std::vector<Eigen::Vector3d> all = uncertain_look_points(rays.footpoints, 2.5 * deg, 3);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0], rays.footpoints[3].p_WF);
  EXPECT_EQ(all[1], rays.footpoints[10].p_WF);
  EXPECT_EQ(all[2], rays.footpoints[23].p_WF);
  // Two at most: the run of 3° (the surest) is left out, the others stay in path order.
  const std::vector<Eigen::Vector3d> two = uncertain_look_points(rays.footpoints, 2.5 * deg, 2);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0], rays.footpoints[10].p_WF);
  EXPECT_EQ(two[1], rays.footpoints[23].p_WF);
  EXPECT_TRUE(uncertain_look_points(rays.footpoints, 7.0 * deg, 3).empty());
  EXPECT_THROW((void)uncertain_look_points(rays.footpoints, 0.0, 3), std::invalid_argument);
  EXPECT_THROW((void)uncertain_look_points(rays.footpoints, std::nan(""), 3), std::invalid_argument);
  EXPECT_THROW((void)uncertain_look_points(rays.footpoints, deg, 0), std::invalid_argument);
}

}  // namespace
}  // namespace vbic::planning
