#include "vbic/perception/front_end.hpp"

#include "perception/scan_fixture.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vbic::perception {
namespace {

struct RenderedBoard {
  testing::SceneData scene = testing::load_scene("board");
  render::CameraRigParams rig_params;
  geometry::Posed X_WC = geometry::look_at_camera_pose(
      Eigen::Vector3d(1.5, 0.0, 0.353553) + 1.0 * Eigen::Vector3d(-0.7071068, 0.1, 0.7071068).normalized(),
      Eigen::Vector3d(1.5, 0.0, 0.353553));
  StereoCalibration calib() const { return {rig_params.intrinsics, rig_params.baseline_m}; }
};

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

TEST(FrontEnd, StereoDepthMatchesTheRenderedDepth) {
  RenderedBoard b;
  render::CameraRig rig(*b.scene.renderer, b.rig_params);
  const render::StereoFrame images = rig.render_stereo(b.X_WC);
  const Frame frame = make_stereo_frame(images.left, images.right, b.calib());
  ASSERT_GT(frame.stereo_count(), static_cast<int>(frame.features.size()) / 2);
  std::vector<double> disparity_error;
  int wrong = 0;
  for (const Feature& f : frame.features) {
    if (!f.has_stereo()) continue;
    const float z = images.left_depth.at(static_cast<int>(std::lround(f.uv.x())), static_cast<int>(std::lround(f.uv.y())));
    if (!(z > 0.0f)) continue;
    const double e = std::abs((f.uv.x() - f.u_right) - b.calib().bf() / z);
    disparity_error.push_back(e);
    wrong += e > 2.0 ? 1 : 0;
  }
  const double med = median(disparity_error);
  std::printf("[ info     ] %d stereo of %zu features: median disparity error %.3f px, %d off by > 2 px\n",
              frame.stereo_count(), frame.features.size(), med, wrong);
  EXPECT_LT(med, 0.2);
  EXPECT_LT(wrong, static_cast<int>(disparity_error.size()) / 50);
}

TEST(FrontEnd, RgbdVirtualRightCoordinate) {
  RenderedBoard b;
  render::CameraRig rig(*b.scene.renderer, b.rig_params);
  const render::RgbdFrame images = rig.render_rgbd(b.X_WC);
  StereoCalibration calib = b.calib();
  calib.baseline_m = 0.08;
  const Frame frame = make_rgbd_frame(images.colour, images.depth, calib);
  ASSERT_GT(frame.stereo_count(), 300);
  for (const Feature& f : frame.features) {
    if (f.has_stereo()) {
      ASSERT_NEAR(f.u_right, f.uv.x() - calib.bf() / f.depth_m, 1e-9);
    }
  }
}

TEST(FrontEnd, WrongUnitsAndSizesGiveClearErrors) {
  StereoCalibration calib{geometry::PinholeIntrinsics::from_horizontal_fov(64, 48, 1.2), 50.0};  // mm by mistake
  try {
    calib.validate();
    FAIL() << "a 50 m baseline was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("millimetres"), std::string::npos) << e.what();
  }
  calib.baseline_m = 0.05;
  io::RgbImage image{64, 48, std::vector<std::uint8_t>(64 * 48 * 3, 100)};
  io::DepthImage depth_mm{64, 48, std::vector<float>(64 * 48, 1500.0f)};  // millimetres, not metres
  EXPECT_NE(check_depth_units(depth_mm).find("millimetres"), std::string::npos);
  EXPECT_THROW((void)make_rgbd_frame(image, depth_mm, calib), std::invalid_argument);
  io::DepthImage depth_m{64, 48, std::vector<float>(64 * 48, 1.5f)};
  EXPECT_TRUE(check_depth_units(depth_m).empty());
  EXPECT_FALSE(check_depth_units(io::DepthImage{64, 48, std::vector<float>(64 * 48, 0.0f)}).empty());
  io::RgbImage small{32, 24, std::vector<std::uint8_t>(32 * 24 * 3, 100)};
  EXPECT_THROW((void)make_stereo_frame(image, small, calib), std::invalid_argument);
  EXPECT_THROW((void)make_rgbd_frame(small, depth_m, calib), std::invalid_argument);
  EXPECT_NO_THROW((void)make_rgbd_frame(image, depth_m, calib));  // featureless but valid
}

TEST(FrontEnd, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const StereoCalibration calib{geometry::PinholeIntrinsics::from_horizontal_fov(64, 48, 1.2), 0.05};
  const io::RgbImage image{64, 48, std::vector<std::uint8_t>(64 * 48 * 3, 100)};
  const io::DepthImage depth{64, 48, std::vector<float>(64 * 48, 1.5f)};
  const auto params_with = [](auto change) {
    FrontEndParams p;
    change(p);
    return p;
  };
  const auto stereo = [&](const FrontEndParams& p) { return [&, p] { (void)make_stereo_frame(image, image, calib, p); }; };
  vbic::testing::expect_all_rejected({
      {"min depth NaN", stereo(params_with([&](auto& p) { p.min_depth_m = kNaN; })), "min_depth_m"},
      {"min depth inf", stereo(params_with([&](auto& p) { p.min_depth_m = kInf; })), "min_depth_m"},
      {"max depth inf", stereo(params_with([&](auto& p) { p.max_depth_m = kInf; })), "max_depth_m"},
      {"max depth below min", stereo(params_with([](auto& p) { p.max_depth_m = 0.05; })), "max_depth_m"},
      {"descriptor distance 300", stereo(params_with([](auto& p) { p.max_descriptor_distance = 300; })), "max_descriptor_distance"},
      {"patch 2^31-1 (v + w overflows)", stereo(params_with([](auto& p) { p.patch_half_size_px = 2147483647; })), "patch_half_size_px"},
      {"search 2^31-1", stereo(params_with([](auto& p) { p.sad_search_px = 2147483647; })), "sad_search_px"},
      {"orb features 0", stereo(params_with([](auto& p) { p.orb.num_features = 0; })), "num_features"},
      {"empty left", [&] { (void)make_stereo_frame(io::RgbImage{}, image, calib); }, "left"},
      {"negative size", [&] { (void)make_stereo_frame(image, io::RgbImage{-2, -2, std::vector<std::uint8_t>(12)}, calib); }, "right"},
      {"baseline inf", [&] { (void)make_stereo_frame(image, image, StereoCalibration{calib.intrinsics, kInf}); }, "baseline_m"},
      {"rgbd: empty depth", [&] { (void)make_rgbd_frame(image, io::DepthImage{}, calib); }, "depth"},
      {"rgbd: depth values missing", [&] { (void)make_rgbd_frame(image, io::DepthImage{64, 48, {}}, calib); }, "depth image holds 0"},
      {"rgbd: all inf", [&] { (void)make_rgbd_frame(image, io::DepthImage{64, 48, std::vector<float>(64 * 48, INFINITY)}, calib); }, "valid"},
  });
  // A huge (finite) timestamp is just a time.
  EXPECT_EQ(make_rgbd_frame(image, depth, calib, {}, 1e300).timestamp_s, 1e300);
}

}  // namespace
}  // namespace vbic::perception
