// The surfaceless EGL backend: what it is, that it draws what the OSMesa backend draws, and that
// two EGL renderers may render at the same time from two threads.
#include "vbic/render/egl_renderer.hpp"

#include "render/render_test_scenes.hpp"
#include "vbic/render/osmesa_renderer.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>

namespace vbic::render {
namespace {

using geometry::Posed;

// A textured quad seen obliquely (so mipmapping and the anisotropic filter both act) in front of
// an untextured, lit one: every stage of the drawing shows in the image.
void add_test_scene(Renderer& r) {
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitY();
  R.col(1) = Eigen::Vector3d::UnitZ();
  R.col(2) = -Eigen::Vector3d::UnitX();
  const Posed X_WT = geometry::make_pose(Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R,
                                         Eigen::Vector3d(2.0, 0.0, 1.0));
  (void)r.add_mesh(testing::make_quad(2.0, testing::checker_texture(512, 3)), X_WT);
  io::TriangleMesh plain = testing::make_quad(0.3);
  plain.diffuse_rgb = Eigen::Vector3f(0.8f, 0.4f, 0.2f);
  (void)r.add_mesh(plain, geometry::make_pose(R, Eigen::Vector3d(1.2, 0.1, 1.0)));
}

Posed camera_pose() { return geometry::look_at_camera_pose({0.0, 0.3, 1.2}, {2.0, 0.0, 1.0}); }

TEST(EglRenderer, DescriptionNamesEglAndTheDriver) {
  const auto renderer = make_egl_renderer();
  const std::string d = renderer->description();
  EXPECT_EQ(d.rfind("EGL (surfaceless): ", 0), 0u) << d;
  EXPECT_NE(d.find("OpenGL"), std::string::npos) << d;
}

TEST(EglRenderer, DrawsWhatTheOsMesaBackendDraws) {
  // Same GL code on the same rasterizer: the images must agree to the bit, or, on a driver that
  // rounds differently, to a grey level on all but a few edge pixels.
  const geometry::PinholeIntrinsics K = testing::vga_intrinsics();
  auto egl = make_egl_renderer();
  auto osmesa = make_osmesa_renderer();
  add_test_scene(*egl);
  add_test_scene(*osmesa);
  const RenderedView a = egl->render(K, camera_pose());
  const RenderedView b = osmesa->render(K, camera_pose());
  ASSERT_EQ(a.colour.rgb.size(), b.colour.rgb.size());
  std::size_t off_by_more_than_one = 0, differ = 0, covered = 0;
  for (std::size_t i = 0; i < a.colour.rgb.size(); ++i) {
    off_by_more_than_one += std::abs(int(a.colour.rgb[i]) - int(b.colour.rgb[i])) > 1 ? 1 : 0;
    differ += a.colour.rgb[i] != b.colour.rgb[i] ? 1 : 0;
  }
  double worst_depth_m = 0.0;
  for (std::size_t i = 0; i < a.depth.depth_m.size(); ++i) {
    covered += a.depth.depth_m[i] > 0.0f ? 1 : 0;
    worst_depth_m = std::max(worst_depth_m, double(std::abs(a.depth.depth_m[i] - b.depth.depth_m[i])));
  }
  std::printf("[ info     ] EGL vs OSMesa: %zu of %zu colour bytes differ, depth by up to %.2g m\n", differ,
              a.colour.rgb.size(), worst_depth_m);
  EXPECT_GT(covered, a.depth.depth_m.size() / 4);  // the scene covers much of the view: the test means something
  EXPECT_LE(off_by_more_than_one, a.colour.rgb.size() / 10000);
  EXPECT_LE(worst_depth_m, 1e-6);
}

TEST(EglRenderer, TwoRenderersRenderConcurrentlyFromTwoThreadsAsTheyDoInTurn) {
  const geometry::PinholeIntrinsics K = testing::vga_intrinsics();
  auto a = make_egl_renderer();
  auto b = make_egl_renderer();
  add_test_scene(*a);
  add_test_scene(*b);
  const RenderedView first = a->render(K, camera_pose());
  const RenderedView other = b->render(K, camera_pose());
  EXPECT_EQ(first.colour.rgb, other.colour.rgb);
  RenderedView from_a[3], from_b[3];
  std::thread ta([&] {
    for (RenderedView& v : from_a) v = a->render(K, camera_pose());
  });
  std::thread tb([&] {
    for (RenderedView& v : from_b) v = b->render(K, camera_pose());
  });
  ta.join();
  tb.join();
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(first.colour.rgb, from_a[i].colour.rgb);
    EXPECT_EQ(first.colour.rgb, from_b[i].colour.rgb);
    EXPECT_EQ(first.depth.depth_m, from_b[i].depth.depth_m);
  }
}

TEST(EglRenderer, RenderersComeAndGoAndTheDisplayFollows) {
  // The display is terminated with the last renderer and made again for the next one.
  const geometry::PinholeIntrinsics K = testing::vga_intrinsics();
  io::RgbImage first;
  for (int round = 0; round < 2; ++round) {
    auto r = make_egl_renderer();
    add_test_scene(*r);
    const RenderedView v = r->render(K, camera_pose());
    if (round == 0) first = v.colour;
    else EXPECT_EQ(first.rgb, v.colour.rgb);
  }
}

TEST(EglRenderer, RejectsInvalidParamsBeforeTouchingEgl) {
  RendererParams params;
  params.max_anisotropy = 0.0f;
  EXPECT_THROW((void)make_egl_renderer(params), std::invalid_argument);
}

TEST(EglRenderer, RejectsEmptyNonFiniteAndHugeInputs) {
  const auto params_with = [](auto change) {
    RendererParams p;
    change(p);
    return p;
  };
  vbic::testing::expect_all_rejected({
      {"anisotropy NaN", [&] { (void)make_egl_renderer(params_with([](auto& p) { p.max_anisotropy = NAN; })); }, "max_anisotropy"},
      {"light direction 1e300", [&] { (void)make_egl_renderer(params_with([](auto& p) { p.light.direction_W = {0, 0, 1e300}; })); }, "direction_W"},
  });
}

}  // namespace
}  // namespace vbic::render
