#include "vbic/io/scenario_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace vbic::io {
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
  for (const auto& entry : std::filesystem::directory_iterator("data/scenarios")) {
    const ScenarioFile s = load_scenario_file(entry.path());
    EXPECT_TRUE(std::filesystem::is_regular_file(s.target.mesh)) << entry.path();
    EXPECT_GT(s.target.box_size.minCoeff(), 0) << entry.path();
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
  EXPECT_EQ(s.camera.mode, "stereo");
  EXPECT_EQ(s.camera.renderer, "osmesa");
  EXPECT_EQ(s.camera.anisotropy, 1);
  EXPECT_EQ(s.scan.passes, 2);
  EXPECT_DOUBLE_EQ(s.gains.control_rate_hz, 200.0);
  EXPECT_EQ(s.state_source, "mocap");
  // The default camera looks along +x_B: z_C = x_B.
  EXPECT_TRUE(s.camera.X_BC.linear().col(2).isApprox(Eigen::Vector3d::UnitX()));
}

TEST(ScenarioFile, ErrorsNameTheKeyAndTheLine) {
  EXPECT_NE(error_of(kMinimal + "scan: {standof_m: 1}\n").find("line 5: unknown key 'standof_m' in scan"), std::string::npos);
  EXPECT_NE(error_of(kMinimal + "scan:\n  passes: many\n").find("line 6: 'passes': expected a number"), std::string::npos);
  EXPECT_NE(error_of(kMinimal + "camera: {mode: sonar}\n").find("expected one of stereo, rgbd"), std::string::npos);
  EXPECT_NE(error_of(kMinimal + "camera: {renderer: vulkan}\n").find("expected one of osmesa, egl"), std::string::npos);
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
}

}  // namespace
}  // namespace vbic::io
