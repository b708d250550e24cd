#include "vbic/render/camera_rig.hpp"

#include "render/render_test_scenes.hpp"
#include "vbic/render/osmesa_renderer.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace vbic::render {
namespace {

using geometry::Posed;

// A wall facing −x_W at x = `distance`, with markers; the camera looks along +x_W from the origin.
Posed wall_pose(double distance) {
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitY();
  R.col(1) = Eigen::Vector3d::UnitZ();
  R.col(2) = -Eigen::Vector3d::UnitX();
  return geometry::make_pose(R, Eigen::Vector3d(distance, 0.0, 0.0));
}

Posed camera_pose() { return geometry::look_at_camera_pose(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()); }

std::unique_ptr<Renderer> wall_scene(double distance, double side, const std::vector<Eigen::Vector2d>& markers_uv) {
  RendererParams params;
  params.light.ambient_rgb = Eigen::Vector3f::Ones();
  params.light.diffuse_rgb = Eigen::Vector3f::Zero();
  auto renderer = make_osmesa_renderer(params);
  (void)renderer->add_mesh(testing::make_quad(side, testing::marker_texture(1024, markers_uv, 20)), wall_pose(distance));
  return renderer;
}

CameraRigParams rig_params() {
  CameraRigParams p;
  p.intrinsics = testing::vga_intrinsics();
  p.baseline_m = 0.06;
  return p;
}

TEST(CameraRig, StereoDisparityIsFocalTimesBaselineOverDepth) {
  for (const double Z : {0.8, 1.5, 3.0}) {
    const double side = 1.2 * Z;  // the marker stays the same size in the image
    auto renderer = wall_scene(Z, side, {{0.45, 0.5}});
    CameraRig rig(*renderer, rig_params());
    const Posed X_WC = camera_pose();
    const StereoFrame frame = rig.render_stereo(X_WC);
    const geometry::PinholeIntrinsics& K = rig.params().intrinsics;
    const Eigen::Vector3d p_W = wall_pose(Z) * testing::quad_point(side, 0.45, 0.5);
    const Eigen::Vector2d left_predicted = K.project(X_WC.inverse() * p_W);
    const Eigen::Vector2d right_predicted = K.project(rig.right_camera_pose(X_WC).inverse() * p_W);
    const double expected_disparity = K.fx * 0.06 / Z;
    EXPECT_NEAR(left_predicted.x() - right_predicted.x(), expected_disparity, 1e-9);
    const auto left = testing::dark_centroid(frame.left, left_predicted, 14, 200.0);
    const auto right = testing::dark_centroid(frame.right, right_predicted, 14, 200.0);
    ASSERT_TRUE(left && right);
    const double disparity = left->x() - right->x();
    std::printf("[ info     ] Z %.1f m: disparity %.3f px, f b / Z = %.3f px\n", Z, disparity, expected_disparity);
    EXPECT_NEAR(disparity, expected_disparity, 0.5);
    EXPECT_NEAR(left->y(), right->y(), 0.1);  // rectified: same row
    EXPECT_NEAR(frame.left_depth.at(320, 240), Z, 1e-4);
  }
}

// Mean and standard deviation of (noisy − true) depth over valid pixels.
struct Stats {
  double mean = 0.0, stddev = 0.0;
  int valid = 0;
};
Stats depth_error_stats(const io::DepthImage& noisy, double Z) {
  double sum = 0.0, sum_sq = 0.0;
  int n = 0;
  for (const float z : noisy.depth_m) {
    if (z <= 0.0f) continue;
    sum += z - Z;
    sum_sq += (z - Z) * (z - Z);
    ++n;
  }
  const double mean = sum / n;
  return {mean, std::sqrt(sum_sq / n - mean * mean), n};
}

TEST(CameraRig, RgbdDepthNoiseGrowsWithRangeAsStated) {
  const CameraRigParams params = rig_params();
  for (const double Z : {0.5, 1.0, 2.0, 4.0}) {
    auto renderer = wall_scene(Z, 3.0 * Z, {});
    CameraRig rig(*renderer, params);
    const RgbdFrame frame = rig.render_rgbd(camera_pose());
    const Stats s = depth_error_stats(frame.depth, Z);
    const double sigma = params.depth_noise.sigma_at(Z);
    std::printf("[ info     ] Z %.1f m: sigma %.2f mm measured, %.2f mm stated (%d px)\n", Z, 1e3 * s.stddev, 1e3 * sigma,
                s.valid);
    ASSERT_EQ(s.valid, 640 * 480);
    EXPECT_NEAR(s.stddev, sigma, 0.01 * sigma);  // 307 200 samples: the estimate is within 0.3 %
    EXPECT_NEAR(s.mean, 0.0, 0.01 * sigma);
  }
  EXPECT_NEAR(params.depth_noise.sigma_at(2.0), 0.005, 1e-12);
}

TEST(CameraRig, DepthIsInvalidOutsideTheRangeAndOnBackground) {
  for (const double Z : {0.15, 7.0}) {
    auto renderer = wall_scene(Z, 3.0 * Z, {});
    CameraRig rig(*renderer, rig_params());
    const RgbdFrame frame = rig.render_rgbd(camera_pose());
    for (const float z : frame.depth.depth_m) ASSERT_EQ(z, 0.0f) << "wall at " << Z << " m";
  }
  auto renderer = wall_scene(2.0, 0.5, {});  // a small wall: most pixels see background
  CameraRig rig(*renderer, rig_params());
  const RgbdFrame frame = rig.render_rgbd(camera_pose());
  EXPECT_EQ(frame.depth.at(5, 5), 0.0f);
  EXPECT_GT(frame.depth.at(320, 240), 1.9f);
}

TEST(CameraRig, NoiseIsDeterministicForASeed) {
  auto renderer = wall_scene(2.0, 6.0, {{0.5, 0.5}});
  CameraRigParams params = rig_params();
  params.image_noise.sigma = 3.0;
  CameraRig a(*renderer, params), b(*renderer, params);
  params.seed = 2;
  CameraRig c(*renderer, params);
  const RgbdFrame fa = a.render_rgbd(camera_pose()), fb = b.render_rgbd(camera_pose()), fc = c.render_rgbd(camera_pose());
  EXPECT_EQ(fa.depth.depth_m, fb.depth.depth_m);
  EXPECT_EQ(fa.colour.rgb, fb.colour.rgb);
  EXPECT_NE(fa.depth.depth_m, fc.depth.depth_m);
  EXPECT_NE(fa.colour.rgb, fc.colour.rgb);
  // The next frame of a rig draws new noise.
  EXPECT_NE(a.render_rgbd(camera_pose()).depth.depth_m, fa.depth.depth_m);
}

TEST(CameraRig, ImageNoiseIsOffByDefaultAndHasTheStatedSigma) {
  auto renderer = wall_scene(2.0, 6.0, {});
  const geometry::PinholeIntrinsics K = rig_params().intrinsics;
  const RenderedView clean = renderer->render(K, camera_pose());
  CameraRig quiet(*renderer, rig_params());
  EXPECT_EQ(quiet.render_stereo(camera_pose()).left.rgb, clean.colour.rgb);
  CameraRigParams params = rig_params();
  params.image_noise.sigma = 4.0;
  CameraRig noisy(*renderer, params);
  const io::RgbImage image = noisy.render_stereo(camera_pose()).left;
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < image.rgb.size(); ++i) sum_sq += std::pow(image.rgb[i] - clean.colour.rgb[i], 2);
  EXPECT_NEAR(std::sqrt(sum_sq / static_cast<double>(image.rgb.size())), 4.0, 0.1);  // rounding adds 1/12 grey²
}

// The mission asks for no left depth when it does not dump frames: the pair and its noise stay
// the same, only the depth is not read back.
TEST(CameraRig, StereoPairWithoutTheLeftDepthIsTheSamePair) {
  auto renderer = wall_scene(2.0, 6.0, {{0.5, 0.5}});
  CameraRigParams params = rig_params();
  params.image_noise.sigma = 3.0;
  CameraRig with(*renderer, params), without(*renderer, params);
  for (int frame = 0; frame < 2; ++frame) {
    const StereoFrame a = with.render_stereo(camera_pose());
    const StereoFrame b = without.render_stereo(camera_pose(), false);
    EXPECT_EQ(a.left.rgb, b.left.rgb);
    EXPECT_EQ(a.right.rgb, b.right.rgb);
    EXPECT_FALSE(a.left_depth.empty());
    EXPECT_TRUE(b.left_depth.empty());
  }
}

TEST(CameraRig, MotionBlurSmearsAlongTheMotionAndKeepsTheMidExposurePose) {
  const double Z = 2.0, side = 3.0;
  auto renderer = wall_scene(Z, side, {{0.5, 0.5}});
  CameraRigParams params = rig_params();
  params.motion_blur.sub_frames = 9;
  params.motion_blur.exposure_s = 0.02;
  params.motion_blur.V_C << 0.0, 0.0, 0.0, 1.0, 0.0, 0.0;  // 1 m/s along x_C: 5.25 px of smear
  CameraRig blurred(*renderer, params);
  const RgbdFrame frame = blurred.render_rgbd(camera_pose());
  const geometry::PinholeIntrinsics& K = params.intrinsics;
  const Eigen::Vector2d predicted = K.project(camera_pose().inverse() * wall_pose(Z).translation());
  const auto centre = testing::dark_centroid(frame.colour, predicted, 16, 200.0);
  ASSERT_TRUE(centre.has_value());
  EXPECT_LT((*centre - predicted).norm(), 0.5);
  // Blur convolves the marker with the motion's box of length s = |v| T fx / Z: the darkness'
  // variance along u grows by s² (N² − 1) / (12 N²) for N sub-frames, across it not at all.
  const auto darkness_variance = [&](const io::RgbImage& image, bool along_u) {
    double w_sum = 0.0, m1 = 0.0, m2 = 0.0;
    for (int dv = -18; dv <= 18; ++dv) {
      for (int du = -18; du <= 18; ++du) {
        const int u = static_cast<int>(std::lround(predicted.x())) + du;
        const int v = static_cast<int>(std::lround(predicted.y())) + dv;
        const double w = std::max(0.0, 200.0 - image.pixel(u, v)[1]);
        const double x = along_u ? u : v;
        w_sum += w;
        m1 += w * x;
        m2 += w * x * x;
      }
    }
    return m2 / w_sum - (m1 / w_sum) * (m1 / w_sum);
  };
  const io::RgbImage sharp = renderer->render(K, camera_pose()).colour;
  const double smear_px = 1.0 * 0.02 * K.fx / Z;
  const double expected_growth = smear_px * smear_px * (81.0 - 1.0) / (12.0 * 81.0);
  EXPECT_NEAR(darkness_variance(frame.colour, true) - darkness_variance(sharp, true), expected_growth, 0.2);
  EXPECT_NEAR(darkness_variance(frame.colour, false) - darkness_variance(sharp, false), 0.0, 0.2);
  EXPECT_NEAR(frame.depth.at(320, 240), Z, 0.05);  // depth from the mid-exposure pose (noisy)
}

TEST(CameraRig, RejectsInvalidParams) {
  auto renderer = make_osmesa_renderer();
  CameraRigParams params = rig_params();
  params.baseline_m = 0.0;
  EXPECT_THROW(CameraRig(*renderer, params), std::invalid_argument);
  params = rig_params();
  params.depth_noise.max_range_m = 0.1;
  EXPECT_THROW(CameraRig(*renderer, params), std::invalid_argument);
  params = rig_params();
  params.motion_blur.sub_frames = 0;
  EXPECT_THROW(CameraRig(*renderer, params), std::invalid_argument);
}

TEST(CameraRig, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  auto renderer = make_osmesa_renderer();
  const auto rig_with = [&](auto change) {
    return [&, change] {
      CameraRigParams p = rig_params();
      change(p);
      CameraRig rig(*renderer, p);
    };
  };
  CameraRig rig(*renderer, rig_params());
  const auto at = [](Eigen::Vector3d p) { return geometry::make_pose(Eigen::Matrix3d::Identity(), p); };
  vbic::testing::expect_all_rejected({
      {"intrinsics fy NaN", rig_with([&](auto& p) { p.intrinsics.fy = kNaN; }), "fy"},
      {"intrinsics too large", rig_with([](auto& p) { p.intrinsics.width = 20000; }), "16384"},
      {"clip NaN", rig_with([&](auto& p) { p.clip.far_m = kNaN; }), "clip"},
      {"clip far 1e300", rig_with([&](auto& p) { p.clip.far_m = kHuge; }), "clip"},
      {"baseline NaN", rig_with([&](auto& p) { p.baseline_m = kNaN; }), "baseline_m"},
      {"baseline 1e300", rig_with([&](auto& p) { p.baseline_m = kHuge; }), "baseline_m"},
      {"depth sigma inf", rig_with([&](auto& p) { p.depth_noise.sigma_constant_m = kInf; }), "depth noise"},
      {"depth sigma 1e300 (its float cast overflows)", rig_with([&](auto& p) { p.depth_noise.sigma_quadratic_per_m = kHuge; }), "depth noise"},
      {"range NaN", rig_with([&](auto& p) { p.depth_noise.min_range_m = kNaN; }), "min_range_m"},
      {"range 1e300", rig_with([&](auto& p) { p.depth_noise.max_range_m = kHuge; }), "max_range_m"},
      {"image noise -1", rig_with([](auto& p) { p.image_noise.sigma = -1; }), "image_noise.sigma"},
      {"image noise NaN", rig_with([&](auto& p) { p.image_noise.sigma = kNaN; }), "image_noise.sigma"},
      {"sub-frames 0", rig_with([](auto& p) { p.motion_blur.sub_frames = 0; }), "sub_frames"},
      {"sub-frames 2^31-1 (renders for ever)", rig_with([](auto& p) { p.motion_blur.sub_frames = 2147483647; }), "sub_frames"},
      {"exposure NaN", rig_with([&](auto& p) { p.motion_blur.exposure_s = kNaN; }), "exposure_s"},
      {"blur twist inf", rig_with([&](auto& p) { p.motion_blur.V_C[2] = kInf; }), "twist"},
      {"render at NaN", [&] { (void)rig.render_stereo(at({kNaN, 0, 0})); }, "X_WC"},
      {"render at 1e300", [&] { (void)rig.render_rgbd(at({0, kHuge, 0})); }, "X_WC"},
  });
}

}  // namespace
}  // namespace vbic::render
