#include "vbic/io/scene_file.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

namespace vbic::io {
namespace {

namespace fs = std::filesystem;

class SceneFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vbic_scene_test_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "scenes");
    fs::create_directories(dir_ / "meshes");
    std::ofstream(dir_ / "meshes" / "board.obj") << "# only its existence is checked\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write_scene(const std::string& text) {
    std::ofstream(dir_ / "scenes" / "s.yaml") << text;
    return dir_ / "scenes" / "s.yaml";
  }
  // The error message of loading `text`, or "" when it loads.
  std::string error_of(const std::string& text) {
    try {
      (void)load_scene_file(write_scene(text));
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

constexpr double kPi = 3.14159265358979323846;

TEST_F(SceneFile, ParsesTargetsPosesBackgroundAndLight) {
  const SceneDescription s = load_scene_file(write_scene(R"(description: two boards
targets:
  - mesh: ../meshes/board.obj
    pose:
      position: [1.5, 0, 0.35]
      rpy_deg: [0, -90, 0]
  - name: second
    mesh: ../meshes/board.obj
    pose: {position: [0, 2, 0], orientation_wxyz: [0.9238795, 0, 0, 0.3826834]}
background_rgb: [0.1, 0.2, 0.3]
light: {ambient: 0.2, diffuse: 0.8, direction: [0, 0, -2]}
)"));
  ASSERT_EQ(s.targets.size(), 2u);
  EXPECT_EQ(s.targets[0].name, "board") << "defaults to the mesh file's stem";
  EXPECT_EQ(s.targets[1].name, "second");
  EXPECT_TRUE(fs::equivalent(s.targets[0].mesh, dir_ / "meshes" / "board.obj")) << "relative to the scene's folder";
  const geometry::Posed& X_WT0 = s.targets[0].X_WT;
  EXPECT_LT((X_WT0.translation() - Eigen::Vector3d(1.5, 0, 0.35)).norm(), 1e-12);
  // Pitch −90° about y turns the target's +z (its outward normal) to world −x.
  EXPECT_LT((X_WT0.linear() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d(-1, 0, 0)).norm(), 1e-12);
  // (cos 22.5°, 0, 0, sin 22.5°) is a 45° yaw: x goes to (1, 1, 0)/√2.
  const Eigen::Vector3d x_W = s.targets[1].X_WT.linear() * Eigen::Vector3d::UnitX();
  EXPECT_LT((x_W - Eigen::Vector3d(1, 1, 0) / std::sqrt(2.0)).norm(), 1e-6);
  EXPECT_LT((s.targets[1].X_WT.linear().transpose() * s.targets[1].X_WT.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT((s.background_rgb - Eigen::Vector3f(0.1f, 0.2f, 0.3f)).norm(), 1e-7f);
  EXPECT_DOUBLE_EQ(s.light.ambient, 0.2);
  EXPECT_LT((s.light.direction_W - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12) << "normalised";
}

TEST_F(SceneFile, RollPitchYawAreFixedAxesXYZ) {
  const SceneDescription s = load_scene_file(write_scene(
      "targets:\n  - mesh: ../meshes/board.obj\n    pose: {rpy_deg: [30, 20, 10]}\n"));
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(10 * kPi / 180, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(20 * kPi / 180, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(30 * kPi / 180, Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
  EXPECT_LT((s.targets[0].X_WT.linear() - expected).norm(), 1e-12);
  EXPECT_LT(s.targets[0].X_WT.translation().norm(), 1e-15) << "position defaults to the origin";
}

TEST_F(SceneFile, UnknownKeysAndWrongTypesNameTheKeyAndLine) {
  std::string e = error_of("targets:\n  - mesh: ../meshes/board.obj\n    pose:\n      positon: [1, 2, 3]\n");
  EXPECT_NE(e.find("line 4"), std::string::npos) << e;
  EXPECT_NE(e.find("'positon'"), std::string::npos) << e;
  EXPECT_NE(e.find("s.yaml"), std::string::npos) << e;

  e = error_of("targets:\n  - mesh: ../meshes/board.obj\n    pose:\n      position: [1, two, 3]\n");
  EXPECT_NE(e.find("line 4"), std::string::npos) << e;
  EXPECT_NE(e.find("'position'"), std::string::npos) << e;

  e = error_of("targets:\n  - mesh: ../meshes/board.obj\n    pose: {position: [1, 2]}\n");
  EXPECT_NE(e.find("list of 3 numbers"), std::string::npos) << e;

  e = error_of("targets:\n  - mesh: ../meshes/board.obj\nlight:\n  ambient: bright\n");
  EXPECT_NE(e.find("line 4"), std::string::npos) << e;
  EXPECT_NE(e.find("'ambient'"), std::string::npos) << e;

  e = error_of("targets: {mesh: ../meshes/board.obj}\n");
  EXPECT_NE(e.find("'targets': expected a list"), std::string::npos) << e;

  e = error_of("targets:\n  - mesh: ../meshes/board.obj\nbackground: [0, 0, 0]\n");
  EXPECT_NE(e.find("line 3"), std::string::npos) << e;
  EXPECT_NE(e.find("'background'"), std::string::npos) << e;
}

TEST_F(SceneFile, RejectsInconsistentContent) {
  EXPECT_NE(error_of("targets:\n  - mesh: ../meshes/nope.obj\n").find("nope.obj' not found"), std::string::npos);
  EXPECT_NE(error_of("targets:\n  - pose: {}\n").find("missing 'mesh'"), std::string::npos);
  EXPECT_NE(error_of("targets:\n  - mesh: ../meshes/board.obj\n    pose: {orientation_wxyz: [1, 1, 0, 0]}\n")
                .find("unit quaternion"),
            std::string::npos);
  EXPECT_NE(error_of("targets:\n  - mesh: ../meshes/board.obj\n    pose: {rpy_deg: [0, 0, 0], orientation_wxyz: [1, 0, 0, 0]}\n")
                .find("not both"),
            std::string::npos);
  EXPECT_NE(error_of("targets:\n  - mesh: ../meshes/board.obj\nbackground_rgb: [0, 0, 2]\n").find("[0, 1]"),
            std::string::npos);
  const std::string syntax = error_of("targets:\n  - mesh: [unclosed\n");
  EXPECT_NE(syntax.find("line"), std::string::npos) << syntax;
  EXPECT_NE(error_of("description: no targets\n").find("missing 'targets'"), std::string::npos);
  EXPECT_THROW((void)load_scene_file(dir_ / "absent.yaml"), std::runtime_error);
}

}  // namespace
}  // namespace vbic::io

namespace vbic::io {
namespace {

// A repeated key was taken silently (the first winning), and a second document ignored.
TEST_F(SceneFile, DuplicateKeysAndSecondDocumentsAreRefused) {
  const std::string target = "targets:\n  - {mesh: ../meshes/board.obj}\n";
  std::string m = error_of(target + "targets:\n  - {mesh: ../meshes/board.obj}\n");
  EXPECT_NE(m.find("line 3: duplicate key 'targets' (first given on line 1); expected each key once"), std::string::npos) << m;
  m = error_of("targets:\n  - {mesh: ../meshes/board.obj, name: a, name: b}\n");
  EXPECT_NE(m.find("line 2: duplicate key 'name' (first given on line 2)"), std::string::npos) << m;
  m = error_of(target + "---\ntargets: []\n");
  EXPECT_NE(m.find("line 4: a second YAML document (after '---'); expected one document per file"), std::string::npos) << m;
  EXPECT_EQ(error_of("---\n" + target), "");
}

TEST_F(SceneFile, RejectsEmptyNonFiniteAndHugeInputs) {
  const std::string target = "targets:\n  - mesh: ../meshes/board.obj\n";
  EXPECT_NE(error_of(target + "    pose: {position: [1e300, 0, 0]}\n").find("line 3"), std::string::npos);
  EXPECT_NE(error_of(target + "    pose: {position: [0, 2e6, 0]}\n").find("within ±1e6 m"), std::string::npos);
  EXPECT_NE(error_of(target + "    pose: {position: [.nan, 0, 0]}\n").find("finite"), std::string::npos);
  EXPECT_NE(error_of(target + "light: {direction: [0, 0, 1e300]}\n").find("finite length"), std::string::npos);
  EXPECT_NE(error_of(target + "light: {direction: [0, 0, 0]}\n").find("non-zero"), std::string::npos);
  EXPECT_NE(error_of(target + "light: {ambient: .inf}\n").find("ambient"), std::string::npos);
  EXPECT_TRUE(load_scene_file(write_scene("targets: []\n")).targets.empty());  // a background-only scene is a scene
  EXPECT_NE(error_of("").find("targets"), std::string::npos) << error_of("");
  vbic::testing::expect_rejected<std::runtime_error>({"empty path", [] { (void)load_scene_file(""); }, ""});
}

}  // namespace
}  // namespace vbic::io
