// The whole mission on a short scenario: it must finish within the issues' floors, repeat
// exactly, and stop with a clear status when a phase cannot succeed.
#include "vbic/scenario/mission.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace vbic::scenario {
namespace {

const char* kQuick = "tests/scenario/data/quick_half_cylinder.yaml";

std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("vbic_mission_test_" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

// "phase:status" of every phase the mission reported, in order.
std::vector<std::string> phase_sequence(const MissionResult& r) {
  std::vector<std::string> sequence;
  for (const PhaseReport& p : r.phases) sequence.push_back(p.name + ":" + p.status);
  return sequence;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Mission, QuickScenarioMeetsTheFloorsAndWritesItsOutputs) {
  const ScenarioFile sc = load_scenario_file(kQuick);
  MissionOptions options;
  options.out_dir = scratch("quick");
  options.dump_every = 5;
  const MissionResult r = run_mission(sc, options);
  ASSERT_EQ(r.status, "ok") << r.message;
  const MissionMetrics& m = r.metrics;
  EXPECT_LT(m.ate_rmse_m, 0.01);
  EXPECT_LT(m.map_median_err_m, 0.003);
  EXPECT_EQ(m.frames_lost, 0);
  EXPECT_DOUBLE_EQ(m.ok_fraction, 1.0);
  EXPECT_LT(m.footpoint_rmse_m, 0.003);
  EXPECT_LT(m.normal_mean_err_deg, 5.0);
  EXPECT_DOUBLE_EQ(m.contact_fraction, 1.0);
  EXPECT_LT(m.force_rmse_N, 0.25);
  EXPECT_LT(m.path_rmse_m, 0.01);
  EXPECT_GE(m.tank_min_J, 5.0);
  // The first touch (issue 13): gentle, kept, and settled on f_d = 5 N within 2 s.
  EXPECT_LE(m.first_touch_peak_N, 5.0 + 0.5);
  EXPECT_EQ(m.contact_losses, 0);
  EXPECT_LE(m.force_settle_s, 2.0);
  // The energy audit closes: within 1 % of the tank's initial 100 J over the whole flight.
  EXPECT_LE(m.energy_balance_drift_J, 1.0);
  EXPECT_EQ(m.camera_frames, m.frames) << "with motion capture the camera runs during the scan only";
  for (const char* name : {"metrics.json", "log.csv", "projected.csv", "map.ply", "trajectory_true.txt",
                           "trajectory_estimated.txt", "figures/third_person.png", "frames/colour/000000.png",
                           "frames/right/000001.png", "frames/depth/000002.png", "frames/poses.txt", "frames/camera.yaml"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(options.out_dir / name)) << name;
  }
  const std::string log = slurp(options.out_dir / "log.csv");
  const std::string header = log.substr(0, log.find('\n'));
  for (const char* column : {"t,phase,x,y,z", "normal_force", "desired_force", "state_x", "state_qz", "energy_balance_J",
                             "environment_J", "thrust_5"}) {
    EXPECT_NE(header.find(column), std::string::npos) << column;
  }
  const std::string json = slurp(options.out_dir / "metrics.json");
  for (const char* key : {"\"status\": \"ok\"", "\"ate_rmse_m\"", "\"map_median_err_m\"", "\"map_points\"",
                          "\"footpoint_rmse_m\"", "\"normal_mean_err_deg\"", "\"ok_fraction\"", "\"force_rmse_N\"",
                          "\"contact_fraction\"", "\"path_rmse_m\"", "\"tank_min_J\"", "\"position_rmse_m\"",
                          "\"first_touch_peak_N\"", "\"force_settle_s\"", "\"energy_balance_drift_J\"",
                          "\"wall_s\"", "\"sim_s\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
  std::filesystem::remove_all(options.out_dir);
}

// The controller flies on the IMU and the feature mapper's camera poses alone, from take-off
// (where the camera already sees the target, so the map is anchored at the known start) to the
// retreat. Measured when added: ATE 3.8 mm, state error 3 mm / 0.15°, force RMS 0.38 N, contact 100 %.
TEST(Mission, TheVisualStateSourceClosesTheLoopOnTheCamera) {
  const ScenarioFile sc =
      load_scenario_file(kQuick, {"state_source=visual", "robot.start_position=[0.55, 0, 1.3]"});
  MissionOptions options;
  options.out_dir = scratch("visual");
  const MissionResult r = run_mission(sc, options);
  ASSERT_EQ(r.status, "ok") << r.message;
  const MissionMetrics& m = r.metrics;
  EXPECT_LT(m.ate_rmse_m, 0.01);
  EXPECT_LT(m.map_median_err_m, 0.003);
  EXPECT_LT(m.footpoint_rmse_m, 0.003);
  EXPECT_DOUBLE_EQ(m.contact_fraction, 1.0);
  EXPECT_LT(m.force_rmse_N, 0.6);
  EXPECT_LT(m.path_rmse_m, 0.01);
  EXPECT_LT(m.state_position_rmse_m, 0.01);
  EXPECT_LT(m.state_attitude_rmse_deg, 0.5);
  // The camera kept running after the scan (approach, contact, slide, retreat), as the state
  // source needs; with motion capture it stops when the scan ends.
  EXPECT_GT(m.camera_frames, m.frames + 50);
  std::filesystem::remove_all(options.out_dir);
}

// Two runs of the same scenario must both succeed and write byte-identical outputs: two runs
// that fail the same way, or write nothing, prove nothing about repeatability.
TEST(Mission, TheSameScenarioAndSeedGiveTheSameRun) {
  const ScenarioFile sc = load_scenario_file(kQuick);
  MissionOptions a, b;
  a.out_dir = scratch("repeat_a");
  b.out_dir = scratch("repeat_b");
  const MissionResult ra = run_mission(sc, a);
  const MissionResult rb = run_mission(sc, b);
  ASSERT_EQ(ra.status, "ok") << ra.message;
  ASSERT_EQ(rb.status, "ok") << rb.message;
  ASSERT_EQ(ra.phases.size(), rb.phases.size());
  for (std::size_t i = 0; i < ra.phases.size(); ++i) {
    EXPECT_EQ(ra.phases[i].name + ":" + ra.phases[i].status, rb.phases[i].name + ":" + rb.phases[i].status);
  }
  for (const char* name : {"log.csv", "projected.csv", "map.ply", "trajectory_estimated.txt", "trajectory_true.txt"}) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(std::filesystem::is_regular_file(a.out_dir / name));
    ASSERT_TRUE(std::filesystem::is_regular_file(b.out_dir / name));
    const std::string from_a = slurp(a.out_dir / name);
    ASSERT_FALSE(from_a.empty());
    // More than a header: the run logged something.
    EXPECT_GT(std::count(from_a.begin(), from_a.end(), '\n'), 2);
    EXPECT_TRUE(from_a == slurp(b.out_dir / name)) << "the two runs differ";
  }
  // The figures the runs report agree exactly too (only the wall-clock time may differ).
  const MissionMetrics& ma = ra.metrics;
  const MissionMetrics& mb = rb.metrics;
  EXPECT_EQ(ma.frames, mb.frames);
  EXPECT_EQ(ma.map_points, mb.map_points);
  EXPECT_EQ(ma.ate_rmse_m, mb.ate_rmse_m);
  EXPECT_EQ(ma.footpoint_rmse_m, mb.footpoint_rmse_m);
  EXPECT_EQ(ma.force_rmse_N, mb.force_rmse_N);
  EXPECT_EQ(ma.path_rmse_m, mb.path_rmse_m);
  EXPECT_EQ(ma.tank_min_J, mb.tank_min_J);
  EXPECT_EQ(ma.sim_s, mb.sim_s);
  std::filesystem::remove_all(a.out_dir);
  std::filesystem::remove_all(b.out_dir);
}

// A mesh exported in millimetres is a target 1000 times too large: refused before anything
// flies, saying so; target.scale reads it in metres, the same mesh as the metres' file.
TEST(Mission, AMeshInMillimetresIsRefusedUntilTargetScaleSaysSo) {
  const ScenarioFile sc = load_scenario_file(kQuick);
  const io::TriangleMesh metres = target_mesh(sc.target);
  io::TriangleMesh millimetres = metres;
  for (Eigen::Vector3f& p : millimetres.positions) p *= 1000.0f;
  const std::filesystem::path dir = scratch("millimetres");
  std::filesystem::create_directories(dir);
  io::save_mesh_obj(dir / "panel_mm.obj", millimetres);
  ScenarioFile mm = sc;
  mm.target.mesh = dir / "panel_mm.obj";
  try {
    (void)target_mesh(mm.target);
    ADD_FAILURE() << "a mesh 1000 times its bounding box was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("panel_mm.obj' spans"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("is the mesh in millimetres or inches? Set target.scale"), std::string::npos) << e.what();
  }
  MissionOptions options;
  options.out_dir = dir / "run";
  EXPECT_THROW((void)run_mission(mm, options), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(options.out_dir / "log.csv")) << "refused before it flew";
  mm.target.scale = 0.001;
  const io::TriangleMesh scaled = target_mesh(mm.target);
  ASSERT_EQ(scaled.positions.size(), metres.positions.size());
  float worst = 0.0f;
  for (std::size_t i = 0; i < scaled.positions.size(); ++i) worst = std::max(worst, (scaled.positions[i] - metres.positions[i]).norm());
  EXPECT_LT(worst, 1e-5f) << "the same mesh as the metres' file, to the OBJ's digits";
  ScenarioFile bad = sc;
  bad.target.scale = 0;
  EXPECT_THROW(validate(bad), std::invalid_argument);
  std::filesystem::remove_all(dir);
}

TEST(Mission, AFeaturelessTargetStopsBeforeFlyingAtIt) {
  ScenarioFile sc = load_scenario_file(kQuick);
  sc.target.mesh = "data/targets/board_featureless/board_featureless.obj";
  sc.target.X_WT = geometry::Posed::Identity();
  // Standing upright, its face (+z_T) towards −x_W.
  sc.target.X_WT.linear() = Eigen::Matrix3d(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()));
  sc.target.X_WT.translation() = Eigen::Vector3d(1.5, 0, 1.5);
  MissionOptions options;
  options.out_dir = scratch("featureless");
  const MissionResult r = run_mission(sc, options);
  EXPECT_TRUE(r.status == "tracking_lost" || r.status == "mapping_failed") << r.status << ": " << r.message;
  for (const PhaseReport& p : r.phases) EXPECT_NE(p.name, "approach") << "it must not fly at an unmapped target";
  EXPECT_TRUE(std::filesystem::is_regular_file(options.out_dir / "metrics.json"));
  std::filesystem::remove_all(options.out_dir);
}

TEST(Mission, ACurveBesideTheTargetStopsAtPlanning) {
  ScenarioFile sc = load_scenario_file(kQuick);
  sc.curve.origin_W = Eigen::Vector3d(0.8, 1.5, 1.5);  // 1.5 m to the side of the panel
  MissionOptions options;
  options.out_dir = scratch("beside");
  const MissionResult r = run_mission(sc, options);
  EXPECT_EQ(r.status, "footpoint_not_ok") << r.message;
  EXPECT_EQ(r.phases.back().name, "plan");
  std::filesystem::remove_all(options.out_dir);
}

// Normals the plan is unsure of get a closer look too. The quick scenario's feature map is
// sparse (300 points) and its normals 1.2° off on average, their σ up to 0.84°; with the bound
// at 0.15° the dense cloud's are taken where surer, the rest (measured: 16 of 25) asks for a
// look, and the plan made again on the finer dense cloud is truer (measured: 0.33°).
TEST(Mission, UncertainNormalsAreLookedAtAgain) {
  const ScenarioFile sc = load_scenario_file(kQuick, {"curve.max_normal_sigma_deg=0.15"});
  MissionOptions options;
  options.out_dir = scratch("unsure");
  const MissionResult r = run_mission(sc, options);
  ASSERT_EQ(r.status, "ok") << r.message;
  const std::vector<std::string> sequence = phase_sequence(r);
  const std::vector<std::string> expected = {"takeoff:ok", "scan:ok",  "mapping:ok", "plan:ok",   "rescan:ok",
                                             "plan:ok",    "approach:ok", "slide:ok", "retreat:ok"};
  ASSERT_EQ(sequence, expected);
  EXPECT_NE(r.phases[3].message.find("still uncertain (sigma > 0.15 deg)"), std::string::npos) << r.phases[3].message;
  EXPECT_LT(r.metrics.normal_mean_err_deg, 0.6) << "the closer look must make the normals truer (1.2° without it)";
  EXPECT_LT(r.metrics.footpoint_rmse_m, 0.001);
  EXPECT_DOUBLE_EQ(r.metrics.contact_fraction, 1.0);
  std::filesystem::remove_all(options.out_dir);
}

// The bundled freeform panel scanned in one pass of 35° instead of two of 60°: both clouds keep a
// hole at the curve's side (measured: footpoint 50 of 150 an edge). The mission must look at
// the hole again from closer, project once more and fly the whole curve. Measured: 1 hole, 10
// frames, 77 796 dense points added; final footpoints 1.22 mm, force RMS 0.121 N. (Until the
// keyframe policy of 2026-12-19 one pass of 60° left a hole where the lemniscate crosses itself;
// with keyframes where the view has changed, that scan's clouds have none.)
TEST(Mission, AHoleInTheFirstProjectionIsLookedAtAgain) {
  const ScenarioFile sc =
      load_scenario_file("data/scenarios/freeform.yaml", {"scan.passes=1", "scan.arc_deg=35"});
  MissionOptions options;
  options.out_dir = scratch("rescan");
  const MissionResult r = run_mission(sc, options);
  ASSERT_EQ(r.status, "ok") << r.message;
  const std::vector<std::string> sequence = phase_sequence(r);
  const std::vector<std::string> expected = {"takeoff:ok", "scan:ok",     "mapping:ok",  "plan:footpoint_not_ok", "rescan:ok",
                                             "plan:ok",    "approach:ok", "slide:ok",    "retreat:ok"};
  ASSERT_EQ(sequence, expected) << "the premise: this scan leaves a hole (if the map got better, find a scan that still leaves one)";
  EXPECT_DOUBLE_EQ(r.metrics.ok_fraction, 1.0);
  EXPECT_LT(r.metrics.footpoint_rmse_m, 0.003);
  EXPECT_DOUBLE_EQ(r.metrics.contact_fraction, 1.0);
  EXPECT_LT(r.metrics.force_rmse_N, 0.3);
  EXPECT_NE(slurp(options.out_dir / "map.ply").find("comment vbic feature map, world frame W"), std::string::npos);
  std::filesystem::remove_all(options.out_dir);
}

// Not "Mission.": these fail before take-off, in milliseconds, and run with the quick tests.
TEST(RunMission, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kNaN;
  const ScenarioFile good = load_scenario_file(kQuick);
  const std::filesystem::path out = scratch("rejects");
  std::filesystem::remove_all(out);
  const auto run_with = [&](auto change, MissionOptions options = {}) {
    return [=] {
      ScenarioFile s = good;
      change(s);
      MissionOptions o = options;
      if (o.out_dir.empty()) o.out_dir = out;
      (void)run_mission(s, o);
    };
  };
  const auto same = [](ScenarioFile&) {};
  MissionOptions negative_dump;
  negative_dump.out_dir = out;
  negative_dump.dump_every = -1;
  vbic::testing::expect_all_rejected({
      {"no out_dir", [&] { (void)run_mission(good, MissionOptions{}); }, "out_dir"},
      {"dump_every -1", run_with(same, negative_dump), "dump_every"},
      {"state source bogus", run_with([](auto& s) { s.state_source = static_cast<autonomy::StateSource>(7); }), "state_source"},
      {"camera at 1e9 Hz (simulated time would stall)", run_with([](auto& s) { s.camera.rate_hz = 1e9; }), "camera.rate_hz"},
      {"scan at 1e-9 m/s (the log would grow without bound)", run_with([](auto& s) { s.scan.speed_mps = 1e-9; }), "scan.speed_mps"},
      {"start NaN", run_with([&](auto& s) { s.robot.start_position_W.x() = kNaN; }), "robot.start_position"},
      {"box 1e300 away", run_with([&](auto& s) { s.target.box_centre_W.y() = kHuge; }), "target.bounding_box.centre"},
      {"curve origin 1e300", run_with([&](auto& s) { s.curve.origin_W.z() = kHuge; }), "curve.origin"},
      {"curve samples 2^31-1", run_with([](auto& s) { s.curve.samples = 2147483647; }), "curve.samples"},
      {"curve spec bogus", run_with([](auto& s) { s.curve.spec = "circle:r=bogus"; }), "curve.spec"},
      {"image 100000 px wide", run_with([](auto& s) { s.camera.width = 100000; }), "camera.width"},
      {"slide at 1e-300 m/s", run_with([](auto& s) { s.timing.slide_speed_mps = 1e-300; }), "timing.slide_speed_mps"},
      {"mass NaN", run_with([&](auto& s) { s.robot.mass_kg = kNaN; }), "robot.mass_kg"},
      {"gusts of 1e300 N", run_with([&](auto& s) { s.noise.wind_gust_N = kHuge; }), "noise.wind_gust_N"},
  });
  EXPECT_FALSE(std::filesystem::exists(out));  // nothing was created or written
}

}  // namespace
}  // namespace vbic::scenario
