#include "vbic/scenario/scenario_file.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <filesystem>
#include <fstream>

namespace vbic::scenario {
namespace {

// One file per test: ctest runs the tests of this file in parallel processes.
std::filesystem::path scratch_file() {
  return std::filesystem::temp_directory_path() /
         (std::string("vbic_scenario_file_") + ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".yaml");
}

std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  const auto path = scratch_file();
  std::ofstream(path) << text;
  try {
    (void)load_scenario_file(path, overrides);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

const std::string kMinimal =
    "target:\n"
    "  mesh: " + std::filesystem::absolute("data/targets/board/board.obj").string() + "\n"
    "  bounding_box: {centre: [1.5, 0, 1.5], size: [0.2, 1, 1]}\n"
    "curve: {origin: [0.8, 0, 1.5]}\n";

TEST(ScenarioFile, BundledScenariosLoad) {
  // The tests' own scenarios too: the reader's range checks must pass every one in the tree.
  for (const char* dir : {"data/scenarios", "tests/scenario/data", "bench/scenarios"}) {
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      if (entry.path().extension() != ".yaml") continue;
      const ScenarioFile s = load_scenario_file(entry.path());
      EXPECT_TRUE(std::filesystem::is_regular_file(s.target.mesh)) << entry.path();
      EXPECT_GT(s.target.box_size.minCoeff(), 0) << entry.path();
    }
  }
  const ScenarioFile h = load_scenario_file("data/scenarios/half_cylinder.yaml");
  EXPECT_EQ(h.curve.spec, "circle:r=0.1");
  EXPECT_DOUBLE_EQ(h.force.start_N, 5.0);
  EXPECT_NEAR(h.target.X_WT.translation().x(), 1.8, 1e-12);
}

TEST(ScenarioFile, DefaultsFillWhatIsNotGiven) {
  EXPECT_EQ(error_of(kMinimal), "");
  const auto path = scratch_file();
  const ScenarioFile s = load_scenario_file(path);
  EXPECT_EQ(s.camera.mode, perception::CameraKind::stereo);
  EXPECT_EQ(s.camera.renderer, render::RendererBackend::osmesa);
  EXPECT_EQ(s.camera.anisotropy, 1);
  EXPECT_EQ(s.scan.passes, 2);
  EXPECT_DOUBLE_EQ(s.gains.control_rate_hz, 200.0);
  EXPECT_EQ(s.state_source, autonomy::StateSource::motion_capture);
  EXPECT_EQ(s.curve.method, planning::ProjectionMethod::fit);
  // The default camera looks along +x_B: z_C = x_B.
  EXPECT_TRUE(s.camera.X_BC.linear().col(2).isApprox(Eigen::Vector3d::UnitX()));
}

TEST(ScenarioFile, ErrorsNameTheKeyAndTheLine) {
  EXPECT_NE(error_of(kMinimal + "scan: {standof_m: 1}\n").find("line 5: unknown key 'standof_m' in scan"), std::string::npos);
  EXPECT_NE(error_of(kMinimal + "scan:\n  passes: many\n").find("line 6: 'passes': expected a number"), std::string::npos);
  // Names are parsed by the modules that own them, and their words reach the user with the line.
  EXPECT_NE(error_of(kMinimal + "camera: {mode: sonar}\n").find("line 5: 'mode': unknown camera kind 'sonar' (expected stereo or rgbd)"),
            std::string::npos);
  EXPECT_NE(error_of(kMinimal + "camera: {renderer: vulkan}\n").find("line 5: 'renderer': unknown renderer backend 'vulkan' (expected osmesa or egl)"),
            std::string::npos);
  EXPECT_NE(error_of(kMinimal + "state_source: gps\n").find("line 5: 'state_source': unknown state source 'gps' (expected mocap or visual)"),
            std::string::npos);
  EXPECT_NE(error_of(kMinimal, {"curve.method=mls"}).find("--set 'curve.method=mls': 'method': unknown projection method 'mls'"),
            std::string::npos);
  for (const char* bad : {"0", "17", "2.5"}) {
    EXPECT_NE(error_of(kMinimal + "camera: {anisotropy: " + bad + "}\n").find("'anisotropy': expected a whole number in [1, 16]"),
              std::string::npos)
        << bad;
  }
  EXPECT_EQ(error_of(kMinimal + "camera: {anisotropy: 8}\n"), "");
  EXPECT_NE(error_of(kMinimal + "force: {start_N: -1}\n").find("'start_N': expected a number >= 0"), std::string::npos);
  EXPECT_NE(error_of("curve: {origin: [0, 0, 0]}\n").find("missing 'target'"), std::string::npos);
  EXPECT_NE(error_of("target: {mesh: nope.obj, bounding_box: {centre: [0,0,0], size: [1,1,1]}}\ncurve: {origin: [0,0,0]}\n")
                .find("not found"),
            std::string::npos);
  EXPECT_NE(error_of(kMinimal + "seed: [1\n").find("YAML syntax error"), std::string::npos);
}

TEST(ScenarioFile, OverridesApplyBeforeTheChecks) {
  const auto path = scratch_file();
  std::ofstream(path) << kMinimal;
  const ScenarioFile s = load_scenario_file(path, {"scan.passes=3", "curve.origin=[0.5, 0.1, 1.2]", "seed=9"});
  EXPECT_EQ(s.scan.passes, 3);
  EXPECT_TRUE(s.curve.origin_W.isApprox(Eigen::Vector3d(0.5, 0.1, 1.2)));
  EXPECT_EQ(s.seed, 9u);
  EXPECT_NE(error_of(kMinimal, {"scan.bogus=1"}).find("unknown key 'bogus' in scan"), std::string::npos);
  EXPECT_NE(error_of(kMinimal, {"novalue"}).find("expected dotted.key=value"), std::string::npos);
  // An error in an override's value names the override, not "line 1" of the file.
  const std::string e = error_of(kMinimal, {"scan.passes=many"});
  EXPECT_NE(e.find("--set 'scan.passes=many': 'passes': expected a number, got 'many'"), std::string::npos) << e;
  EXPECT_EQ(e.find("line 1"), std::string::npos) << e;
  const std::string r = error_of(kMinimal, {"camera={rate_hz: 1e9}"});
  EXPECT_NE(r.find("--set 'camera={rate_hz: 1e9}': 'rate_hz': expected a number in [0.1, 100] Hz"), std::string::npos) << r;
}

}  // namespace
}  // namespace vbic::scenario

namespace vbic::scenario {
namespace {

void expect_error(const std::string& text, const std::string& fragment, const std::vector<std::string>& overrides = {}) {
  const std::string e = error_of(text, overrides);
  EXPECT_NE(e.find(fragment), std::string::npos) << "got: '" << e << "'\nwanted: '" << fragment << "'";
}

// Values that once made a run hang (no simulated time passing, a flight of 1e9 s) or fail late
// with a message naming no key: each is refused with its key, its line and its range.
TEST(ScenarioFile, ValuesOutsidePhysicalRangesAreRefused) {
  expect_error(kMinimal + "camera: {rate_hz: 1e9}\n", "line 5: 'rate_hz': expected a number in [0.1, 100] Hz, got 1e9");
  expect_error(kMinimal + "scan: {speed_mps: 1e-9}\n", "line 5: 'speed_mps': expected a number in [0.01, 2] m/s, got 1e-9");
  expect_error(kMinimal + "gains:\n  control_rate_hz: 5\n",
               "line 6: 'control_rate_hz': expected a number in [10, 2000] Hz, got 5");
  expect_error(kMinimal + "timing: {slide_speed_mps: 1e-9}\n", "'slide_speed_mps': expected a number in [0.001, 1] m/s");
  expect_error(kMinimal + "scan: {standoff_m: 1e300}\n", "'standoff_m': expected a number in [0.1, 100] m");
  expect_error(kMinimal + "robot: {start_position: [1e300, 0, 0.3]}\n",
               "line 5: 'start_position': expected coordinates within ±1000 m, got [1e+300, 0, 0.3]");
  expect_error("target:\n  mesh: " + std::filesystem::absolute("data/targets/board/board.obj").string() +
                   "\n  bounding_box: {centre: [1e300, 0, 1.5], size: [0.2, 1, 1]}\ncurve: {origin: [0.8, 0, 1.5]}\n",
               "line 3: 'centre': expected coordinates within ±1000 m, got [1e+300, 0, 1.5]");
  expect_error(kMinimal + "robot: {start_position: [1.5, 0.1, 0.3]}\n",
               "line 5: 'start_position' [1.5, 0.1, 0.3] is inside the bounding box's footprint");
  // Derived: each value in range, but together a take-off and scan of hours.
  expect_error(kMinimal + "robot: {start_position: [900, 0, 0.3]}\nscan: {speed_mps: 0.05}\n",
               "line 6: the take-off and scan would fly about 908 m at scan.speed_mps = 0.05 m/s, about 18151 s; "
               "expected at most 3600 s");
  EXPECT_EQ(error_of(kMinimal + "camera: {rate_hz: 30}\nscan: {speed_mps: 0.3}\ngains: {control_rate_hz: 500}\n"), "");
}

// The attitude keys of the plan's wrench envelope: `roll_deg: free` or a number, a tilt bound.
TEST(ScenarioFile, RollMayBeLeftFreeAndTheTiltIsBounded) {
  const std::string base =
      "target:\n"
      "  mesh: " + std::filesystem::absolute("data/targets/board/board.obj").string() + "\n"
      "  bounding_box: {centre: [1.5, 0, 1.5], size: [0.2, 1, 1]}\n";
  const auto load = [&](const std::string& curve) {
    const auto path = scratch_file();
    std::ofstream(path) << base << curve;
    return load_scenario_file(path);
  };
  const ScenarioFile fixed = load("curve: {origin: [0.8, 0, 1.5], roll_deg: 15}\n");
  EXPECT_FALSE(fixed.curve.roll_free);
  EXPECT_DOUBLE_EQ(fixed.curve.roll_deg, 15.0);
  EXPECT_DOUBLE_EQ(fixed.curve.max_tilt_deg, 0.0);
  EXPECT_TRUE(load("curve: {origin: [0.8, 0, 1.5]}\n").curve.roll_free);  // not given: free
  const ScenarioFile free = load("curve: {origin: [0.8, 0, 1.5], roll_deg: free, max_tilt_deg: 5}\n");
  EXPECT_TRUE(free.curve.roll_free);
  EXPECT_DOUBLE_EQ(free.curve.max_tilt_deg, 5.0);
  expect_error(base + "curve: {origin: [0.8, 0, 1.5], max_tilt_deg: 45}\n",
               "line 4: 'max_tilt_deg': expected a number in [0, 30] deg, got 45");
  expect_error(base + "curve: {origin: [0.8, 0, 1.5], roll_deg: loose}\n", "roll_deg");
}

// The force loop and the force sensor: off and ideal unless given; their values are bounded.
TEST(ScenarioFile, TheForceLoopAndItsSensorAreOptInAndBounded) {
  const auto load = [&](const std::string& extra) {
    const auto path = scratch_file();
    std::ofstream(path) << kMinimal << extra;
    return load_scenario_file(path);
  };
  const ScenarioFile plain = load("");
  EXPECT_FALSE(plain.gains.force_feedback.enabled);
  EXPECT_EQ(plain.noise.force_sensor_noise_N, 0.0);
  EXPECT_EQ(plain.noise.force_sensor_bias_N, 0.0);
  EXPECT_EQ(plain.noise.force_sensor_bandwidth_hz, 0.0);
  const ScenarioFile on = load("gains: {force_feedback: true, force_feedback_hz: 2}\n"
                               "noise: {force_sensor_noise_N: 0.05, force_sensor_bias_N: 0.02, force_sensor_bandwidth_hz: 100}\n");
  EXPECT_TRUE(on.gains.force_feedback.enabled);
  EXPECT_DOUBLE_EQ(on.gains.force_feedback.bandwidth_hz, 2.0);
  EXPECT_DOUBLE_EQ(on.noise.force_sensor_noise_N, 0.05);
  EXPECT_DOUBLE_EQ(on.noise.force_sensor_bias_N, 0.02);
  EXPECT_DOUBLE_EQ(on.noise.force_sensor_bandwidth_hz, 100.0);
  EXPECT_NE(error_of(kMinimal + "gains: {force_feedback: maybe}\n").find("force_feedback"), std::string::npos);
  EXPECT_NE(error_of(kMinimal + "gains: {force_feedback_hz: 50}\n").find("expected a number in [0.01, 20] Hz"), std::string::npos);
  EXPECT_NE(error_of(kMinimal + "noise: {force_sensor_noise_N: -1}\n").find("force_sensor_noise_N"), std::string::npos);
  EXPECT_NE(error_of(kMinimal + "noise: {force_sensor_gain: 1}\n").find("force_sensor_gain"), std::string::npos);
}

// What `vbic run` writes into a run folder: the overrides in order, and the file after them as
// YAML (scenario.resolved.yaml), which loads, from anywhere, to the same scenario.
TEST(ScenarioFile, KeepsItsOverridesAndTheResolvedYamlLoadsToTheSameScenario) {
  const auto path = scratch_file();
  std::ofstream(path) << kMinimal << "seed: 4\n";
  const std::vector<std::string> overrides = {"plant.preset=realistic", "curve.origin=[0.7,0.1,1.4]", "seed=9"};
  const ScenarioFile s = load_scenario_file(path, overrides);
  EXPECT_EQ(s.overrides, overrides);
  EXPECT_EQ(load_scenario_file(path).overrides.size(), 0u);
  const std::filesystem::path elsewhere = std::filesystem::temp_directory_path() / "vbic_resolved_elsewhere";
  std::filesystem::create_directories(elsewhere);
  const std::filesystem::path resolved = elsewhere / (path.stem().string() + ".resolved.yaml");
  std::ofstream(resolved) << s.resolved_yaml;
  const ScenarioFile again = load_scenario_file(resolved);
  EXPECT_EQ(again.seed, 9u);
  EXPECT_EQ(again.plant.preset, "realistic");
  EXPECT_EQ(again.plant.mass_error, s.plant.mass_error);
  EXPECT_EQ(again.curve.origin_W, Eigen::Vector3d(0.7, 0.1, 1.4));
  EXPECT_EQ(again.target.mesh, std::filesystem::absolute(s.target.mesh).lexically_normal());
  EXPECT_TRUE(again.target.mesh.is_absolute());
  EXPECT_EQ(again.resolved_yaml, s.resolved_yaml);
  std::filesystem::remove(resolved);
}

// The plant (sim/plant_deviation.hpp): exact unless told, a preset of a real build's
// tolerances that single keys override, every value bounded, the idle below the top speed.
TEST(ScenarioFile, ThePlantIsExactUnlessToldAndItsPresetCanBeOverridden) {
  const auto load = [&](const std::string& extra, const std::vector<std::string>& overrides = {}) {
    const auto path = scratch_file();
    std::ofstream(path) << kMinimal << extra;
    return load_scenario_file(path, overrides);
  };
  const ScenarioFile plain = load("");
  EXPECT_EQ(plain.plant.preset, "exact");
  EXPECT_EQ(plain.plant.mass_error, 0.0);
  EXPECT_EQ(plain.plant.max_thrust_rate_N_per_s, 0.0);
  const ScenarioFile::Plant realistic = ScenarioFile::Plant::realistic();
  const ScenarioFile preset = load("plant: {preset: realistic}\n");
  EXPECT_EQ(preset.plant.preset, "realistic");
  EXPECT_EQ(preset.plant.mass_error, realistic.mass_error);
  EXPECT_EQ(preset.plant.com_offset_m, realistic.com_offset_m);
  EXPECT_EQ(preset.plant.idle_thrust_N, realistic.idle_thrust_N);
  EXPECT_EQ(preset.plant.max_thrust_rate_N_per_s, realistic.max_thrust_rate_N_per_s);
  EXPECT_GT(realistic.mass_error, 0.0);
  // A key beside the preset wins, in the file or from --set, whatever the order.
  const ScenarioFile mixed = load("plant: {com_offset_m: 0.02, preset: realistic}\n");
  EXPECT_EQ(mixed.plant.com_offset_m, 0.02);
  EXPECT_EQ(mixed.plant.mass_error, realistic.mass_error);
  const ScenarioFile set = load("", {"plant.preset=realistic", "plant.mass_error=0"});
  EXPECT_EQ(set.plant.mass_error, 0.0);
  EXPECT_EQ(set.plant.inertia_error, realistic.inertia_error);
  const ScenarioFile keys = load("plant: {mass_error: 0.1, inertia_error: 0.2, rotor_tilt_deg: 2, rotor_position_m: 0.005,\n"
                                 "  thrust_coefficient_error: 0.03, drag_coefficient_error: 0.04, motor_time_constant_error: 0.3,\n"
                                 "  idle_thrust_N: 0.3, max_thrust_N: 11, max_thrust_rate_N_per_s: 150}\n");
  EXPECT_EQ(keys.plant.preset, "exact");
  EXPECT_EQ(keys.plant.mass_error, 0.1);
  EXPECT_EQ(keys.plant.inertia_error, 0.2);
  EXPECT_EQ(keys.plant.rotor_tilt_deg, 2.0);
  EXPECT_EQ(keys.plant.rotor_position_m, 0.005);
  EXPECT_EQ(keys.plant.thrust_coefficient_error, 0.03);
  EXPECT_EQ(keys.plant.drag_coefficient_error, 0.04);
  EXPECT_EQ(keys.plant.motor_time_constant_error, 0.3);
  EXPECT_EQ(keys.plant.idle_thrust_N, 0.3);
  EXPECT_EQ(keys.plant.max_thrust_N, 11.0);
  EXPECT_EQ(keys.plant.max_thrust_rate_N_per_s, 150.0);
  EXPECT_NE(error_of(kMinimal + "plant: {preset: sloppy}\n").find("'preset': unknown plant preset 'sloppy' (expected exact or realistic)"), std::string::npos);
  EXPECT_NE(error_of(kMinimal + "plant: {mass_error: 0.7}\n").find("'mass_error': expected a number in [0, 0.5]"),
            std::string::npos);
  EXPECT_NE(error_of(kMinimal + "plant: {com_offset_m: -0.01}\n").find("'com_offset_m'"), std::string::npos);
  EXPECT_NE(error_of(kMinimal + "plant: {rotor_tilt_deg: 45}\n").find("'rotor_tilt_deg'"), std::string::npos);
  EXPECT_NE(error_of(kMinimal + "plant: {mass_err: 0.1}\n").find("unknown key 'mass_err'"), std::string::npos);
  const std::string idle = error_of(kMinimal + "plant: {idle_thrust_N: 13}\n");
  EXPECT_NE(idle.find("'idle_thrust_N' 13 N: expected below the top speed's thrust 12.5 N"), std::string::npos) << idle;
  EXPECT_NE(idle.find("line"), std::string::npos) << idle;
  EXPECT_NE(error_of(kMinimal + "plant: {idle_thrust_N: 5, max_thrust_N: 4}\n").find("top speed's thrust 4 N"),
            std::string::npos);
  EXPECT_NE(error_of(kMinimal, {"plant.max_thrust_rate_N_per_s=-1"}).find("--set"), std::string::npos);
}

// yaml-cpp keeps the first of two equal keys and ignores a second document: both were taken
// silently. Each is refused with the key and both lines.
TEST(ScenarioFile, DuplicateKeysAndSecondDocumentsAreRefused) {
  expect_error(kMinimal + "seed: 1\nseed: abc\n", "line 6: duplicate key 'seed' (first given on line 5); expected each key once");
  expect_error(kMinimal + "target: {mesh: other.obj}\n", "line 5: duplicate key 'target' (first given on line 1)");
  expect_error(kMinimal + "force: {start_N: 5, start_N: -5}\n", "line 5: duplicate key 'start_N' (first given on line 5)");
  expect_error(kMinimal + "---\nseed: 2\n", "line 6: a second YAML document (after '---'); expected one document per file");
  expect_error(kMinimal, "--set 'force={start_N: 5, start_N: -5}': duplicate key 'start_N'", {"force={start_N: 5, start_N: -5}"});
  expect_error(kMinimal + "description: " + std::string(1000, '[') + std::string(1000, ']') + "\n", "nested");
}

// The curve, its plane and its size were checked only in the plan phase, after 28 s of flight
// that had already replaced outputs; now when the file is read, through planning's parsers.
TEST(ScenarioFile, TheCurveIsCheckedWhenTheFileIsRead) {
  const std::string box = "target:\n  mesh: " + std::filesystem::absolute("data/targets/board/board.obj").string() +
                          "\n  bounding_box: {centre: [1.5, 0, 1.5], size: [0.2, 1, 1]}\n";
  expect_error(box + "curve:\n  origin: [0.8, 0, 1.5]\n  spec: circle:r=bogus\n", "line 6: 'spec' 'circle:r=bogus': ");
  expect_error(box + "curve:\n  origin: [0.8, 0, 1.5]\n  spec: spiral:r=1\n", "line 6: 'spec' 'spiral:r=1': ");
  expect_error(box + "curve:\n  origin: [0.8, 0, 1.5]\n  direction: [1, 0, 0]\n  up: [-2, 0, 0]\n",
               "line 7: 'up' [-2, 0, 0] and 'direction' [1, 0, 0] make no curve plane (make_curve_plane: expected up not parallel");
  expect_error(box + "curve:\n  origin: [0.8, 0, 1.5]\n  direction: [0, 0, 1]\n  up: [0, 0, 3]\n",
               "make no curve plane");
  expect_error(box + "curve:\n  origin: [0.8, 0, 1.5]\n  spec: circle:r=1e5\n",
               "line 6: 'spec' 'circle:r=1e5': the curve reaches");
  expect_error(box + "curve:\n  origin: [0.8, 0, 1.5]\n  spec: polyline:missing.csv\n",
               "line 6: 'spec' 'polyline:missing.csv': cannot open the polyline file");
  // A polyline beside the scenario file is read as the mission will read it.
  const auto csv = scratch_file().parent_path() / "vbic_scenario_file_curve.csv";
  std::ofstream(csv) << "x,y\n0,0\n0.1,0\n";
  EXPECT_EQ(error_of(box + "curve:\n  origin: [0.8, 0, 1.5]\n  spec: polyline:" + csv.filename().string() + "\n"), "");
  std::ofstream(csv) << "x,y\n0,0\n0,0\n";
  expect_error(box + "curve:\n  origin: [0.8, 0, 1.5]\n  spec: polyline:" + csv.filename().string() + "\n",
               "line 6: 'spec' 'polyline:vbic_scenario_file_curve.csv': ");
  std::filesystem::remove(csv);
}

TEST(ScenarioFile, ValidateRejectsEmptyNonFiniteAndHugeValuesByKey) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  // Every file in the tree passes; a ScenarioFile made in code gets the same checks by key.
  for (const char* dir : {"data/scenarios", "tests/scenario/data", "bench/scenarios"}) {
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      if (entry.path().extension() != ".yaml") continue;
      EXPECT_NO_THROW(validate(load_scenario_file(entry.path()))) << entry.path();
    }
  }
  const ScenarioFile good = load_scenario_file("data/scenarios/half_cylinder.yaml");
  const auto with = [&](auto change) {
    return [=] {
      ScenarioFile s = good;
      change(s);
      validate(s);
    };
  };
  vbic::testing::expect_all_rejected({
      {"no mesh", with([](auto& s) { s.target.mesh.clear(); }), "'target.mesh'"},
      {"target pose NaN", with([&](auto& s) { s.target.X_WT.translation().x() = kNaN; }), "'target.pose'"},
      {"box size 0", with([](auto& s) { s.target.box_size.z() = 0; }), "'target.bounding_box.size'"},
      {"stiffness inf", with([&](auto& s) { s.target.stiffness_N_per_m = kInf; }), "'target.stiffness_N_per_m'"},
      {"tilt 85", with([](auto& s) { s.robot.tilt_deg = 85; }), "'robot.tilt_deg'"},
      {"start 1e300", with([&](auto& s) { s.robot.start_position_W.z() = kHuge; }), "'robot.start_position'"},
      {"control 1 Hz", with([](auto& s) { s.gains.control_rate_hz = 1; }), "'gains.control_rate_hz'"},
      {"tanks out of order", with([](auto& s) { s.gains.tank.min_J = 1000; }), "'gains'"},
      {"camera mode bogus", with([](auto& s) { s.camera.mode = static_cast<perception::CameraKind>(5); }), "'camera.mode'"},
      {"camera width 0", with([](auto& s) { s.camera.width = 0; }), "'camera.width'"},
      {"camera rate NaN", with([&](auto& s) { s.camera.rate_hz = kNaN; }), "'camera.rate_hz'"},
      {"camera mount NaN", with([&](auto& s) { s.camera.X_BC.linear()(0, 0) = kNaN; }), "'camera.mount'"},
      {"passes 11", with([](auto& s) { s.scan.passes = 11; }), "'scan.passes'"},
      {"direction zero", with([](auto& s) { s.curve.direction_W.setZero(); }), "'curve.direction'"},
      {"up NaN", with([&](auto& s) { s.curve.up_W = Eigen::Vector3d(0, 0, kNaN); }), "'curve.up'"},
      {"up along the direction", with([](auto& s) { s.curve.up_W = s.curve.direction_W; }), "'curve.up'"},
      {"method bogus", with([](auto& s) { s.curve.method = static_cast<planning::ProjectionMethod>(9); }), "'curve.method'"},
      {"force -1", with([](auto& s) { s.force.end_N = -1; }), "'force.end_N'"},
      {"touch 1 m/s", with([](auto& s) { s.timing.touch_speed_mps = 1; }), "'timing.touch_speed_mps'"},
      {"latency 2 s", with([](auto& s) { s.noise.vision_latency_s = 2; }), "'noise.vision_latency_s'"},
      {"plant preset bogus", with([](auto& s) { s.plant.preset = "sloppy"; }), "'plant.preset'"},
      {"plant mass NaN", with([&](auto& s) { s.plant.mass_error = kNaN; }), "'plant.mass_error'"},
      {"plant tilt 20", with([](auto& s) { s.plant.rotor_tilt_deg = 20; }), "'plant.rotor_tilt_deg'"},
      {"plant rate inf", with([&](auto& s) { s.plant.max_thrust_rate_N_per_s = kInf; }), "'plant.max_thrust_rate_N_per_s'"},
      {"plant idle at the top", with([](auto& s) { s.plant.idle_thrust_N = 12.5; }), "'plant.idle_thrust_N'"},
      {"start inside the box", with([](auto& s) { s.robot.start_position_W = s.target.box_centre_W; }), "'robot.start_position'"},
      {"an hour-long scan", with([](auto& s) { s.scan.arc_deg = 360; s.scan.speed_mps = 0.01; s.robot.start_position_W.x() = -900; }), "'scan.speed_mps'"},
      {"a curve too large for the world", with([](auto& s) { s.curve.spec = "circle:r=5000"; }), "'curve.spec'"},
  });
}

}  // namespace
}  // namespace vbic::scenario
