// Backend specifics: driver, resizing, argument checks, several renderers, threads.
#include "vbic/render/osmesa_renderer.hpp"

#include "render/render_test_scenes.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cmath>
#include <stdexcept>
#include <thread>

namespace vbic::render {
namespace {

using geometry::Posed;

constexpr double kSide = 1.0;
const std::vector<Eigen::Vector2d> kMarkersUv = {{0.5, 0.5}, {0.25, 0.7}, {0.7, 0.3}};

Posed quad_pose() {
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitY();
  R.col(1) = Eigen::Vector3d::UnitZ();
  R.col(2) = -Eigen::Vector3d::UnitX();
  return geometry::make_pose(R, Eigen::Vector3d(2.0, 0.0, 1.0));
}

Posed camera_pose() { return geometry::look_at_camera_pose({0.1, 0.1, 1.05}, {2.0, 0.0, 1.0}); }

std::unique_ptr<Renderer> marker_scene() {
  RendererParams params;
  params.light.ambient_rgb = Eigen::Vector3f::Ones();
  params.light.diffuse_rgb = Eigen::Vector3f::Zero();
  auto renderer = make_osmesa_renderer(params);
  (void)renderer->add_mesh(testing::make_quad(kSide, testing::marker_texture(512, kMarkersUv, 16)), quad_pose());
  return renderer;
}

// Largest distance between the markers' centroids and their projections.
double max_marker_error(const io::RgbImage& image, const geometry::PinholeIntrinsics& K) {
  double worst = 0.0;
  for (const Eigen::Vector2d& uv : kMarkersUv) {
    const Eigen::Vector3d p_W = quad_pose() * testing::quad_point(kSide, uv.x(), uv.y());
    const Eigen::Vector2d predicted = K.project(camera_pose().inverse() * p_W);
    const auto measured = testing::dark_centroid(image, predicted, 12, 200.0);
    if (!measured) return 1e9;
    worst = std::max(worst, (*measured - predicted).norm());
  }
  return worst;
}

TEST(OsMesaRenderer, DescriptionNamesTheDriver) {
  auto renderer = make_osmesa_renderer();
  EXPECT_NE(renderer->description().find("OSMesa"), std::string::npos) << renderer->description();
  EXPECT_NE(renderer->description().find("OpenGL"), std::string::npos) << renderer->description();
  std::printf("[ info     ] %s\n", renderer->description().c_str());
}

TEST(OsMesaRenderer, FramebufferFollowsTheIntrinsicsSize) {
  auto renderer = marker_scene();
  const geometry::PinholeIntrinsics vga = testing::vga_intrinsics();
  geometry::PinholeIntrinsics qvga = vga;  // half resolution: pixel edges, not centres, scale
  qvga.width = 320;
  qvga.height = 240;
  qvga.fx = vga.fx / 2;
  qvga.fy = vga.fy / 2;
  qvga.cx = (vga.cx + 0.5) / 2 - 0.5;
  qvga.cy = (vga.cy + 0.5) / 2 - 0.5;
  geometry::PinholeIntrinsics wide = vga;
  wide.width = 1000;
  wide.height = 300;
  wide.cy = 150.0;
  for (const geometry::PinholeIntrinsics& K : {vga, qvga, wide, vga}) {
    const RenderedView view = renderer->render(K, camera_pose());
    ASSERT_EQ(view.colour.width, K.width);
    ASSERT_EQ(view.colour.height, K.height);
    ASSERT_EQ(view.colour.rgb.size(), 3u * K.width * K.height);
    ASSERT_EQ(view.depth.depth_m.size(), static_cast<std::size_t>(K.width) * K.height);
    EXPECT_LT(max_marker_error(view.colour, K), 0.5) << K.width << " x " << K.height;
  }
}

TEST(OsMesaRenderer, RendersAreDeterministicAcrossRenderersAndThreads) {
  auto a = marker_scene();
  auto b = marker_scene();
  const geometry::PinholeIntrinsics K = testing::vga_intrinsics();
  const RenderedView first = a->render(K, camera_pose());
  const RenderedView other = b->render(K, camera_pose());
  const RenderedView again = a->render(K, camera_pose());
  EXPECT_EQ(first.colour.rgb, other.colour.rgb);
  EXPECT_EQ(first.colour.rgb, again.colour.rgb);
  EXPECT_EQ(first.depth.depth_m, again.depth.depth_m);
  // Calls may come from any thread, also concurrently (they are serialized).
  RenderedView from_thread_a, from_thread_b;
  std::thread ta([&] { from_thread_a = a->render(K, camera_pose()); });
  std::thread tb([&] { from_thread_b = b->render(K, camera_pose()); });
  ta.join();
  tb.join();
  EXPECT_EQ(first.colour.rgb, from_thread_a.colour.rgb);
  EXPECT_EQ(first.colour.rgb, from_thread_b.colour.rgb);
  EXPECT_EQ(first.depth.depth_m, from_thread_b.depth.depth_m);
}

TEST(OsMesaRenderer, RejectsInvalidInputNamingIt) {
  auto renderer = make_osmesa_renderer();
  const geometry::PinholeIntrinsics K = testing::vga_intrinsics();
  geometry::PinholeIntrinsics bad_K = K;
  bad_K.fx = 0.0;
  EXPECT_THROW((void)renderer->render(bad_K, camera_pose()), std::invalid_argument);
  EXPECT_THROW((void)renderer->render(K, camera_pose(), {0.0, 10.0}), std::invalid_argument);
  EXPECT_THROW((void)renderer->render(K, camera_pose(), {2.0, 1.0}), std::invalid_argument);
  Posed sheared = camera_pose();
  sheared.linear()(0, 1) += 0.1;
  EXPECT_THROW((void)renderer->render(K, sheared), std::invalid_argument);
  EXPECT_THROW(renderer->set_pose(MeshId{0}, Posed::Identity()), std::invalid_argument);
  io::TriangleMesh broken = testing::make_quad(1.0);
  broken.triangles.push_back({0, 1, 4});
  try {
    (void)renderer->add_mesh(broken);
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("triangle 2"), std::string::npos) << e.what();
  }
  io::TriangleMesh short_texture = testing::make_quad(1.0, testing::checker_texture(8, 1));
  short_texture.texture.rgb.pop_back();
  EXPECT_THROW((void)renderer->add_mesh(short_texture), std::invalid_argument);
  EXPECT_EQ(renderer->mesh_count(), 0);
  EXPECT_THROW(renderer->set_background(Eigen::Vector3f(0.0f, 2.0f, 0.0f)), std::invalid_argument);
  RendererParams params;
  params.max_anisotropy = 0.5f;
  EXPECT_THROW((void)make_osmesa_renderer(params), std::invalid_argument);
}

TEST(OsMesaRenderer, MeshWithoutNormalsOrTextureIsDrawnInItsColour) {
  RendererParams params;
  params.light.ambient_rgb = Eigen::Vector3f::Constant(0.5f);
  params.light.diffuse_rgb = Eigen::Vector3f::Constant(0.5f);
  params.light.direction_W = Eigen::Vector3d::UnitX();  // head-on onto the quad
  auto renderer = make_osmesa_renderer(params);
  io::TriangleMesh quad = testing::make_quad(2.0);
  quad.normals.clear();  // computed from the counter-clockwise triangles: +z_T
  quad.diffuse_rgb = Eigen::Vector3f(1.0f, 0.5f, 0.0f);
  (void)renderer->add_mesh(quad, quad_pose());
  const RenderedView view = renderer->render(testing::vga_intrinsics(), camera_pose());
  const std::uint8_t* c = view.colour.pixel(320, 240);
  EXPECT_NEAR(c[0], 255, 1);
  EXPECT_NEAR(c[1], 128, 1);
  EXPECT_NEAR(c[2], 0, 1);
}

TEST(OsMesaRenderer, RejectsEmptyNonFiniteAndHugeInputs) {
  const auto params_with = [](auto change) {
    RendererParams p;
    change(p);
    return p;
  };
  vbic::testing::expect_all_rejected({
      {"anisotropy inf", [&] { (void)make_osmesa_renderer(params_with([](auto& p) { p.max_anisotropy = INFINITY; })); }, "max_anisotropy"},
      {"light NaN", [&] { (void)make_osmesa_renderer(params_with([](auto& p) { p.light.ambient_rgb.x() = NAN; })); }, "ambient_rgb"},
  });
}

}  // namespace
}  // namespace vbic::render
