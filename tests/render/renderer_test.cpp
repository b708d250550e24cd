// Geometry of the rendered images against the pinhole model, through every backend.
#include "vbic/render/renderer.hpp"

#include "vbic/geometry/point_cloud.hpp"

#include "render/render_test_scenes.hpp"
#include "vbic/render/renderer_backend.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>

namespace vbic::render {
namespace {

using geometry::Posed;
using testing::quad_point;

constexpr double kDeg = std::numbers::pi / 180.0;

// Unshaded albedo: marker tests threshold exact texture values.
RendererParams unlit_params() {
  RendererParams p;
  p.light.ambient_rgb = Eigen::Vector3f::Ones();
  p.light.diffuse_rgb = Eigen::Vector3f::Zero();
  return p;
}

// A quad facing −x_W centred at p_WT: x_T = −y_W (image right), y_T = z_W (up), z_T = −x_W.
Posed facing_camera(const Eigen::Vector3d& p_WT, double yaw_rad = 0.0) {
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitY();
  R.col(1) = Eigen::Vector3d::UnitZ();
  R.col(2) = -Eigen::Vector3d::UnitX();
  return geometry::make_pose(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R, p_WT);
}

Posed camera_at(const Eigen::Vector3d& p_WC, const Eigen::Vector3d& target, double roll_rad = 0.0) {
  Posed X_WC = geometry::look_at_camera_pose(p_WC, target);
  X_WC.linear() = X_WC.linear() * Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X_WC;
}

// Analytic Z of the ray through pixel (u, v) on the plane (p_C, n_C); NaN when parallel.
double plane_depth(const geometry::PinholeIntrinsics& K, int u, int v, const Eigen::Vector3d& p_C, const Eigen::Vector3d& n_C) {
  const Eigen::Vector3d d = K.unproject(double(u), double(v), 1.0);
  return n_C.dot(p_C) / n_C.dot(d);
}

// Each test runs on each backend: the images must follow the pinhole model whichever made them.
class RendererOnEachBackend : public ::testing::TestWithParam<RendererBackend> {
 protected:
  [[nodiscard]] std::unique_ptr<Renderer> make(const RendererParams& params = {}) const {
    return make_renderer(GetParam(), params);
  }
};

TEST_P(RendererOnEachBackend, MarkersLandOnThePixelsTheIntrinsicsPredictFromTwoPoses) {
  const double side = 1.5;
  const std::vector<Eigen::Vector2d> markers_uv = {{0.5, 0.5}, {0.2, 0.3}, {0.75, 0.8}, {0.3, 0.7}, {0.8, 0.25}};
  auto renderer = make(unlit_params());
  const Posed X_WT = facing_camera(Eigen::Vector3d(2.0, 0.0, 1.0));
  (void)renderer->add_mesh(testing::make_quad(side, testing::marker_texture(1024, markers_uv, 24)), X_WT);
  const geometry::PinholeIntrinsics K = testing::vga_intrinsics();
  // Fronto-parallel, then oblique with roll: the markers move as the poses predict.
  for (const Posed& X_WC : {camera_at({0.0, 0.0, 1.0}, {2.0, 0.0, 1.0}),
                            camera_at({0.4, 0.5, 1.3}, {2.0, -0.1, 0.9}, 12.0 * kDeg)}) {
    const RenderedView view = renderer->render(K, X_WC);
    double max_error_px = 0.0;
    for (const Eigen::Vector2d& uv : markers_uv) {
      const Eigen::Vector3d p_W = X_WT * quad_point(side, uv.x(), uv.y());
      const Eigen::Vector2d predicted = K.project(X_WC.inverse() * p_W);
      const auto measured = testing::dark_centroid(view.colour, predicted, 14, 200.0);
      ASSERT_TRUE(measured.has_value()) << "marker at uv " << uv.transpose() << " not seen";
      const double error = (*measured - predicted).norm();
      EXPECT_LT(error, 0.5) << "marker uv " << uv.transpose() << " predicted " << predicted.transpose()
                            << " measured " << measured->transpose();
      max_error_px = std::max(max_error_px, error);
    }
    std::printf("[ info     ] marker centroid vs projection: max error %.3f px\n", max_error_px);
  }
}

TEST_P(RendererOnEachBackend, DepthOfAFrontoParallelPlaneIsExact) {
  auto renderer = make(unlit_params());
  (void)renderer->add_mesh(testing::make_quad(4.0), facing_camera(Eigen::Vector3d(2.0, 0.0, 1.0)));
  const geometry::PinholeIntrinsics K = testing::vga_intrinsics();
  const RenderedView view = renderer->render(K, camera_at({0.0, 0.0, 1.0}, {2.0, 0.0, 1.0}));
  ASSERT_EQ(view.depth.width, K.width);
  ASSERT_EQ(view.depth.height, K.height);
  double max_error = 0.0, sum_error = 0.0;
  for (const float z : view.depth.depth_m) {
    const double e = std::abs(z - 2.0);
    max_error = std::max(max_error, e);
    sum_error += e;
  }
  std::printf("[ info     ] fronto-parallel plane at 2 m: depth error max %.3g m, mean %.3g m\n", max_error,
              sum_error / static_cast<double>(view.depth.depth_m.size()));
  EXPECT_LT(max_error, 1e-3);
}

TEST_P(RendererOnEachBackend, DepthOfATiltedPlaneMatchesTheRayPlaneIntersectionAndBackgroundIsZero) {
  const double side = 2.0;
  RendererParams params = unlit_params();
  params.background_rgb = Eigen::Vector3f(0.2f, 0.4f, 0.6f);
  auto renderer = make(params);
  const Posed X_WT = facing_camera(Eigen::Vector3d(2.0, 0.1, 1.0), 45.0 * kDeg);
  (void)renderer->add_mesh(testing::make_quad(side, testing::checker_texture(256, 16)), X_WT);
  const geometry::PinholeIntrinsics K = testing::vga_intrinsics();
  const Posed X_WC = camera_at({-0.2, 0.0, 1.1}, {2.0, 0.0, 1.0}, 5.0 * kDeg);
  const RenderedView view = renderer->render(K, X_WC);
  const Posed X_CT = X_WC.inverse() * X_WT;
  const Eigen::Vector3d p_C = X_CT.translation(), n_C = X_CT.linear().col(2);
  const double margin_m = 0.01;  // pixels this close to the quad's edge may go either way
  double max_error = 0.0, sum_error = 0.0;
  int on_plane = 0, background = 0;
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const double Z = plane_depth(K, u, v, p_C, n_C);
      const Eigen::Vector3d p_T = X_CT.inverse() * K.unproject(double(u), double(v), Z);
      const double extent = std::max(std::abs(p_T.x()), std::abs(p_T.y()));
      const float z = view.depth.at(u, v);
      if (Z > 0.0 && extent < 0.5 * side - margin_m) {
        ASSERT_GT(z, 0.0f) << "pixel " << u << ", " << v << " should see the plane";
        const double e = std::abs(z - Z);
        max_error = std::max(max_error, e);
        sum_error += e;
        ++on_plane;
      } else if (Z <= 0.0 || extent > 0.5 * side + margin_m) {
        ASSERT_EQ(z, 0.0f) << "pixel " << u << ", " << v << " should be background";
        const std::uint8_t* c = view.colour.pixel(u, v);
        ASSERT_EQ(c[0], 51);
        ASSERT_EQ(c[1], 102);
        ASSERT_EQ(c[2], 153);
        ++background;
      }
    }
  }
  std::printf("[ info     ] 45-degree plane (%d px, Z 1.3-3 m): depth error max %.3g m, mean %.3g m; %d background px\n",
              on_plane, max_error, sum_error / on_plane, background);
  EXPECT_GT(on_plane, 50000);
  EXPECT_GT(background, 20000);
  EXPECT_LT(max_error, 1e-3);
}

TEST_P(RendererOnEachBackend, SetPoseMovesAMeshAndSetVisibleHidesIt) {
  const double side = 0.5;
  auto renderer = make(unlit_params());
  const MeshId id = renderer->add_mesh(testing::make_quad(side, testing::marker_texture(256, {{0.5, 0.5}}, 24)),
                                       facing_camera(Eigen::Vector3d(2.0, 0.0, 1.0)));
  EXPECT_EQ(renderer->mesh_count(), 1);
  const geometry::PinholeIntrinsics K = testing::vga_intrinsics();
  const Posed X_WC = camera_at({0.0, 0.0, 1.0}, {2.0, 0.0, 1.0});
  const Posed X_WT = facing_camera(Eigen::Vector3d(2.5, -0.3, 1.2), 20.0 * kDeg);
  renderer->set_pose(id, X_WT);
  const RenderedView moved = renderer->render(K, X_WC);
  const Eigen::Vector2d predicted = K.project(X_WC.inverse() * X_WT.translation());
  const auto measured = testing::dark_centroid(moved.colour, predicted, 10, 200.0);
  ASSERT_TRUE(measured.has_value());
  EXPECT_LT((*measured - predicted).norm(), 0.5);

  renderer->set_visible(id, false);
  const RenderedView hidden = renderer->render(K, X_WC);
  for (const float z : hidden.depth.depth_m) ASSERT_EQ(z, 0.0f);
  renderer->set_visible(id, true);
  EXPECT_GT(renderer->render(K, X_WC).depth.at(static_cast<int>(predicted.x()), static_cast<int>(predicted.y())), 0.0f);
}

// Standard deviation of the green channel in a centred window of half-size r.
double window_stddev(const io::RgbImage& image, const Eigen::Vector2d& centre, int r) {
  double sum = 0.0, sum_sq = 0.0;
  int n = 0;
  for (int v = static_cast<int>(centre.y()) - r; v <= static_cast<int>(centre.y()) + r; ++v) {
    for (int u = static_cast<int>(centre.x()) - r; u <= static_cast<int>(centre.x()) + r; ++u) {
      const double g = image.pixel(u, v)[1];
      sum += g;
      sum_sq += g * g;
      ++n;
    }
  }
  const double mean = sum / n;
  return std::sqrt(std::max(0.0, sum_sq / n - mean * mean));
}

TEST_P(RendererOnEachBackend, MipmapsKeepDistantTextureFromAliasing) {
  // One-texel checker on a 1 m quad at 6 m: about 12 texels per pixel.
  const geometry::PinholeIntrinsics K = testing::vga_intrinsics();
  const Posed X_WC = camera_at({-4.0, 0.0, 1.0}, {2.0, 0.0, 1.0});
  const Posed X_WT = facing_camera(Eigen::Vector3d(2.0, 0.0, 1.0), 30.0 * kDeg);
  const Eigen::Vector2d centre = K.project(X_WC.inverse() * X_WT.translation());
  double stddev[2] = {0.0, 0.0};
  for (const bool mipmaps : {true, false}) {
    RendererParams params = unlit_params();
    params.mipmaps = mipmaps;
    params.max_anisotropy = 1.0f;  // llvmpipe's anisotropic sampling averages even without mipmaps
    auto renderer = make(params);
    (void)renderer->add_mesh(testing::make_quad(1.0, testing::checker_texture(1024, 1)), X_WT);
    stddev[mipmaps ? 0 : 1] = window_stddev(renderer->render(K, X_WC).colour, centre, 25);
  }
  std::printf("[ info     ] distant 1-texel checker: grey stddev %.1f with mipmaps, %.1f without\n", stddev[0], stddev[1]);
  EXPECT_LT(stddev[0], 10.0);
  EXPECT_GT(stddev[1], 40.0);
}

// Root-mean-square difference of two colour images over the pixels where `mask` is non-zero.
double masked_rms(const io::RgbImage& a, const io::RgbImage& b, const io::DepthImage& mask) {
  double sum_sq = 0.0;
  std::size_t n = 0;
  for (int v = 0; v < a.height; ++v) {
    for (int u = 0; u < a.width; ++u) {
      if (mask.at(u, v) <= 0.0f) continue;
      for (int c = 0; c < 3; ++c) {
        const double d = double(a.pixel(u, v)[c]) - double(b.pixel(u, v)[c]);
        sum_sq += d * d;
      }
      n += 3;
    }
  }
  return n > 0 ? std::sqrt(sum_sq / n) : 0.0;
}

TEST_P(RendererOnEachBackend, AnisotropyMattersAtGrazingIncidenceAndEightProbesKeepIt) {
  // A bundled target's texture on the floor, seen from 0.5 m above it. The reference is the same
  // view rendered 4 × 4 times larger (anisotropy 16) and box-filtered down: what an ideal filter
  // gives. Isotropic mipmapping (max_anisotropy 1) blurs along the view, most at grazing
  // incidence.
  const io::RgbImage texture = io::read_rgb_image("data/targets/board/board.png");
  const geometry::PinholeIntrinsics K = testing::vga_intrinsics();
  geometry::PinholeIntrinsics K4 = K;
  K4.width *= 4;
  K4.height *= 4;
  K4.fx *= 4;
  K4.fy *= 4;
  K4.cx = 4 * (K.cx + 0.5) - 0.5;  // pixel u of K is the mean of pixels 4u … 4u + 3 of K4
  K4.cy = 4 * (K.cy + 0.5) - 0.5;
  const float sharp = 8.0f;  // the setting recommended where images are the product
  // Looking 20° down: incidence 70°–87° over the image; 50° down: 13°–67°.
  for (const double down_deg : {20.0, 50.0}) {
    const Posed X_WC = camera_at({-1.6, 0.0, 0.5}, {0.0, 0.0, 0.5 - 1.6 * std::tan(down_deg * kDeg)});
    const auto render_with = [&](float anisotropy, const geometry::PinholeIntrinsics& k) {
      RendererParams params = unlit_params();
      params.max_anisotropy = anisotropy;
      auto renderer = make(params);
      (void)renderer->add_mesh(testing::make_quad(3.0, texture));  // in the world x–y plane, facing up
      return renderer->render(k, X_WC);
    };
    const RenderedView big = render_with(16.0f, K4);
    io::RgbImage reference{K.width, K.height, std::vector<std::uint8_t>(3 * std::size_t(K.width) * K.height)};
    for (int v = 0; v < K.height; ++v) {
      for (int u = 0; u < K.width; ++u) {
        for (int c = 0; c < 3; ++c) {
          int sum = 0;
          for (int j = 0; j < 4; ++j) {
            for (int i = 0; i < 4; ++i) sum += big.colour.pixel(4 * u + i, 4 * v + j)[c];
          }
          reference.pixel(u, v)[c] = static_cast<std::uint8_t>((sum + 8) / 16);
        }
      }
    }
    const auto rms_with = [&](float anisotropy) {
      const RenderedView view = render_with(anisotropy, K);
      return masked_rms(view.colour, reference, view.depth);
    };
    const double rms_isotropic = rms_with(1.0f), rms_16 = rms_with(16.0f);
    const double rms_sharp = rms_with(sharp);
    std::printf("[ info     ] board texture %.0f deg down: RMS to the supersampled reference %.2f (anisotropy 1), "
                "%.2f (16), %.2f (%g) grey levels\n",
                down_deg, rms_isotropic, rms_16, rms_sharp, sharp);
    EXPECT_LT(rms_sharp, 1.1 * rms_16);
    EXPECT_GT(rms_isotropic, 2.0 * rms_16);  // the measure sees the blur anisotropy removes
    // Measured 1.6 (20° down) and 0.8 (50°) grey levels with the bounded filter of gl_scene.cpp;
    // llvmpipe's own anisotropic filter gave 5.2 and 2.6.
    EXPECT_LT(rms_sharp, down_deg < 30.0 ? 2.5 : 1.2);
  }
}

TEST_P(RendererOnEachBackend, LambertShadingFollowsTheLightDirection) {
  RendererParams params;
  params.light.ambient_rgb = Eigen::Vector3f::Constant(0.3f);
  params.light.diffuse_rgb = Eigen::Vector3f::Constant(0.7f);
  auto renderer = make(params);
  io::TriangleMesh quad = testing::make_quad(4.0);
  quad.diffuse_rgb = Eigen::Vector3f::Ones();
  (void)renderer->add_mesh(quad, facing_camera(Eigen::Vector3d(2.0, 0.0, 1.0)));
  const geometry::PinholeIntrinsics K = testing::vga_intrinsics();
  const Posed X_WC = camera_at({0.0, 0.0, 1.0}, {2.0, 0.0, 1.0});
  for (const double angle : {0.0, 60.0 * kDeg, 100.0 * kDeg}) {
    DirectionalLight light = params.light;
    light.direction_W = Eigen::Vector3d(std::cos(angle), std::sin(angle), 0.0);  // travelling towards +x
    renderer->set_light(light);
    const RenderedView view = renderer->render(K, X_WC, {}, RenderOutputs::colour_only);
    EXPECT_TRUE(view.depth.empty());
    const double expected = 255.0 * std::min(1.0, 0.3 + 0.7 * std::max(0.0, std::cos(angle)));
    EXPECT_NEAR(view.colour.pixel(320, 240)[0], expected, 1.5) << "light at " << angle / kDeg << " deg";
  }
}

// An axis-aligned cube of side `side_m` centred at T's origin, 8 shared vertices, faces wound
// counter-clockwise seen from outside: a closed surface.
io::TriangleMesh make_cube(double side_m) {
  io::TriangleMesh cube;
  const float h = static_cast<float>(side_m / 2);
  for (int k = 0; k < 8; ++k) cube.positions.emplace_back(k & 1 ? h : -h, k & 2 ? h : -h, k & 4 ? h : -h);
  // Quads (a, b, c, d) counter-clockwise seen from outside: −x, +x, −y, +y, −z, +z.
  const int quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& q : quads) {
    cube.triangles.emplace_back(q[0], q[1], q[2]);
    cube.triangles.emplace_back(q[0], q[2], q[3]);
  }
  cube.diffuse_rgb = Eigen::Vector3f(0.9f, 0.5f, 0.2f);
  return cube;
}

TEST_P(RendererOnEachBackend, ClosedMeshesAreCulledOnlyWhereThatChangesNothing) {
  const geometry::PinholeIntrinsics K = testing::vga_intrinsics();
  const Posed X_WT = geometry::make_pose(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(),
                                         Eigen::Vector3d(2.0, 0.0, 1.0));
  const auto render_cube = [&](bool cull_closed, const Posed& X_WC) {
    RendererParams params;
    params.cull_closed_meshes = cull_closed;
    auto renderer = make(params);
    (void)renderer->add_mesh(make_cube(0.8), X_WT);
    return renderer->render(K, X_WC);
  };
  // Outside: the same image whether the back faces are drawn or not.
  const Posed outside = camera_at({0.3, 0.4, 1.5}, {2.0, 0.0, 1.0});
  const RenderedView culled = render_cube(true, outside), drawn = render_cube(false, outside);
  int seen = 0, differ = 0;
  double worst_depth = 0.0;
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      seen += drawn.depth.at(u, v) > 0.0f ? 1 : 0;
      const bool same = std::equal(culled.colour.pixel(u, v), culled.colour.pixel(u, v) + 3, drawn.colour.pixel(u, v));
      differ += same ? 0 : 1;
      worst_depth = std::max(worst_depth, double(std::abs(culled.depth.at(u, v) - drawn.depth.at(u, v))));
    }
  }
  std::printf("[ info     ] cube seen from outside: %d of %d pixels differ, depth by up to %.3g m\n", differ, seen, worst_depth);
  // Only silhouette pixels where a back face ties in depth with the front face it meets may differ.
  EXPECT_LE(differ, seen / 5000 + 2);
  EXPECT_LT(worst_depth, 1e-5);
  EXPECT_GT(culled.depth.at(320, 240), 0.0f);
  // Inside the cube, or so close that the near plane cuts it: only back faces are in view, and
  // they must still be drawn.
  for (const Posed& X_WC : {camera_at({2.0, 0.0, 1.0}, {3.0, 0.1, 1.0}),
                            camera_at(X_WT * Eigen::Vector3d(-0.42, 0.0, 0.0), X_WT.translation())}) {
    const RenderedView view = render_cube(true, X_WC);
    EXPECT_GT(view.depth.at(320, 240), 0.0f) << "camera at " << X_WC.translation().transpose();
  }
}

// A panel wound away from the camera, its normals towards it (as exported meshes come), or
// without normals, is shaded as its twin wound towards it; an inside-out closed cube is drawn
// as the cube, back faces culled or not. (Shaded by the winding alone, the first came out lit
// from behind: darker.)
TEST_P(RendererOnEachBackend, AMeshWoundTheOtherWayIsShadedAndCulledAsItsTwin) {
  const geometry::PinholeIntrinsics K = testing::vga_intrinsics();
  const auto reversed = [](io::TriangleMesh m) {
    for (Eigen::Vector3i& t : m.triangles) std::swap(t[1], t[2]);
    return m;
  };
  // Pixels that differ, and by how many grey levels at most (depth in mm).
  const auto differences = [&](const RenderedView& a, const RenderedView& b) {
    int differ = 0, worst = 0;
    for (int v = 0; v < K.height; ++v) {
      for (int u = 0; u < K.width; ++u) {
        int d = static_cast<int>(std::lround(1e3 * std::abs(a.depth.at(u, v) - b.depth.at(u, v))));
        for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(a.colour.pixel(u, v)[c]) - int(b.colour.pixel(u, v)[c])));
        differ += d > 0 ? 1 : 0;
        worst = std::max(worst, d);
      }
    }
    return std::pair(differ, worst);
  };
  RendererParams params;
  params.light.direction_W = Eigen::Vector3d(1.0, 0.3, -0.5);  // lights the side the camera sees
  const Posed X_WC = camera_at({0.0, 0.3, 1.2}, {2.0, 0.0, 1.0});
  const auto render_one = [&](const io::TriangleMesh& mesh, const Posed& X_WT, const RendererParams& p) {
    auto renderer = make(p);
    (void)renderer->add_mesh(mesh, X_WT);
    return renderer->render(K, X_WC);
  };
  io::TriangleMesh quad = testing::make_quad(1.5, testing::checker_texture(256, 16));
  io::TriangleMesh bare = quad;
  bare.normals.clear();
  const Posed X_WQ = facing_camera(Eigen::Vector3d(2.0, 0.0, 1.0), 0.3);
  const RenderedView original = render_one(quad, X_WQ, params);
  // Wound away, normals towards the camera: turned back by the renderer, the same image.
  EXPECT_EQ(differences(original, render_one(reversed(quad), X_WQ, params)).first, 0);
  // Without normals nothing says which side is out: drawn wound away, shaded as seen; the
  // triangles' corners come in another order, which moves a few texels by a rounding.
  const auto [differ, worst] = differences(original, render_one(reversed(bare), X_WQ, params));
  std::printf("[ info     ] panel wound away, no normals: %d pixels differ, by up to %d grey levels\n", differ, worst);
  EXPECT_LE(differ, 500);  // 78 when written
  EXPECT_LE(worst, 2);
  double grey = 0;
  for (int u = 300; u < 340; ++u) grey += original.colour.pixel(u, 240)[0];
  EXPECT_GT(grey / 40, 40.0);  // lit: the light falls on the side the camera sees

  const Posed X_WT = geometry::make_pose(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(),
                                         Eigen::Vector3d(2.0, 0.0, 1.0));
  for (const bool cull_closed : {true, false}) {
    RendererParams p = params;
    p.cull_closed_meshes = cull_closed;
    EXPECT_EQ(differences(render_one(make_cube(0.8), X_WT, p), render_one(reversed(make_cube(0.8)), X_WT, p)).first, 0)
        << "cull " << cull_closed;
  }
}

TEST_P(RendererOnEachBackend, ClosedMeshesAreRecognisedAcrossDuplicatedSeamVertices) {
  // The cube with 4 vertices per face, as exporters write per-face normals and uvs, wound
  // inside out. Recognised as one closed part across its seams, it is turned outwards before it
  // is drawn, so that its near faces are not culled as back faces: the near face is seen, culled
  // or not. (Not recognised, each triangle would be a part of its own, kept as it is, and the far
  // face would show through culled, 0.8 m deeper.)
  const io::TriangleMesh shared = make_cube(0.8);
  io::TriangleMesh split;
  for (const Eigen::Vector3i& t : shared.triangles) {
    const int base = static_cast<int>(split.positions.size());
    for (int k = 2; k >= 0; --k) split.positions.push_back(shared.positions[static_cast<std::size_t>(t[k])]);
    split.triangles.emplace_back(base, base + 1, base + 2);
  }
  const geometry::PinholeIntrinsics K = testing::vga_intrinsics();
  const Posed X_WC = camera_at({0.0, 0.0, 1.0}, {2.0, 0.0, 1.0});
  for (const bool cull_closed : {false, true}) {
    RendererParams params;
    params.cull_closed_meshes = cull_closed;
    auto renderer = make(params);
    (void)renderer->add_mesh(split, geometry::make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(2.0, 0.0, 1.0)));
    EXPECT_NEAR(renderer->render(K, X_WC).depth.at(320, 240), 1.6, 1e-4) << "cull " << cull_closed;
  }
}

TEST_P(RendererOnEachBackend, BackFaceCullingHidesAQuadSeenFromBehindOnlyWhenAsked) {
  const geometry::PinholeIntrinsics K = testing::vga_intrinsics();
  const Posed X_WC = camera_at({0.0, 0.0, 1.0}, {2.0, 0.0, 1.0});
  const Posed X_WT = facing_camera(Eigen::Vector3d(2.0, 0.0, 1.0), std::numbers::pi);  // its back to us
  for (const bool cull : {false, true}) {
    RendererParams params;
    params.cull_back_faces = cull;
    auto renderer = make(params);
    (void)renderer->add_mesh(testing::make_quad(1.0), X_WT);
    EXPECT_EQ(renderer->render(K, X_WC).depth.at(320, 240) > 0.0f, !cull) << "cull " << cull;
  }
}

// A wavy open sheet of n × n cells, 1.2 m a side, in T's x–y plane, textured: seen from both
// sides, its normals spread by ±35°.
io::TriangleMesh make_wavy_sheet(int n) {
  io::TriangleMesh sheet;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      const double s = double(i) / n, t = double(j) / n;
      sheet.positions.emplace_back(static_cast<float>(1.2 * (s - 0.5)), static_cast<float>(1.2 * (t - 0.5)),
                                   static_cast<float>(0.06 * std::sin(12.0 * s) * std::cos(9.0 * t)));
      sheet.uvs.emplace_back(static_cast<float>(s), static_cast<float>(t));
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      sheet.triangles.emplace_back(a, b, d);
      sheet.triangles.emplace_back(a, d, c);
    }
  }
  sheet.texture = testing::checker_texture(256, 16);
  return sheet;
}

// Skipping runs of triangles a view cannot see (outside the frustum, or all facing away where
// back faces are culled) must leave every colour byte and every depth value as drawing the whole
// mesh gives, from any camera: outside, close enough that the near plane cuts the mesh, inside,
// looking away, with the mesh half out of the image, and at grazing incidence.
TEST_P(RendererOnEachBackend, SkippingHiddenClustersLeavesEveryPixelAsDrawingEverything) {
  const geometry::PinholeIntrinsics K = testing::vga_intrinsics();
  const Posed X_WS = geometry::make_pose(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix(),
                                         Eigen::Vector3d(2.0, 0.0, 1.0));
  const Posed X_WP = facing_camera(Eigen::Vector3d(2.6, 0.9, 1.0), 0.5);
  const std::vector<Posed> cameras = {
      camera_at({0.0, 0.0, 1.0}, {2.0, 0.0, 1.0}),             // both in view
      camera_at({0.9, 0.3, 1.4}, {2.0, 0.1, 0.9}, 20 * kDeg),  // close, rolled
      camera_at({1.5, -0.3, 1.0}, {2.0, 0.6, 1.0}),            // the sphere half out of the image
      camera_at({2.0, -0.42, 1.0}, {2.0, 0.0, 1.0}),           // the near plane cuts the sphere
      camera_at({2.05, 0.0, 1.02}, {2.6, 0.9, 1.0}),           // inside the sphere
      camera_at({0.0, 0.0, 1.0}, {-2.0, 0.3, 1.0}),            // looking away
      camera_at({3.4, 1.8, 1.0}, {2.0, 0.0, 1.0}),             // the sheet from behind
      camera_at({2.0, -0.8, 1.02}, {2.6, 0.9, 1.0}),           // grazing along the sheet
  };
  for (const bool cull_all : {false, true}) {
    const auto render_all = [&](bool skip) {
      RendererParams params;
      params.skip_hidden_clusters = skip;
      params.cull_back_faces = cull_all;
      params.background_rgb = Eigen::Vector3f(0.1f, 0.2f, 0.3f);
      auto renderer = make(params);
      (void)renderer->add_mesh(testing::make_uv_sphere(0.4, 128, 101, testing::checker_texture(512, 16)), X_WS);
      (void)renderer->add_mesh(make_wavy_sheet(80), X_WP);
      std::vector<RenderedView> views;
      for (const Posed& X_WC : cameras) views.push_back(renderer->render(K, X_WC));
      return views;
    };
    const std::vector<RenderedView> skipped = render_all(true), drawn = render_all(false);
    for (std::size_t k = 0; k < cameras.size(); ++k) {
      int differ = 0, seen = 0;
      for (std::size_t i = 0; i < drawn[k].colour.rgb.size(); ++i) differ += skipped[k].colour.rgb[i] != drawn[k].colour.rgb[i];
      for (std::size_t i = 0; i < drawn[k].depth.depth_m.size(); ++i) {
        differ += skipped[k].depth.depth_m[i] != drawn[k].depth.depth_m[i];
        seen += drawn[k].depth.depth_m[i] > 0.0f;
      }
      EXPECT_EQ(differ, 0) << "camera " << k << ", cull all " << cull_all << ": colour bytes or depths differ";
      if (k != 5) {
        EXPECT_GT(seen, 1000) << "camera " << k << " should see the scene";
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, RendererOnEachBackend, ::testing::ValuesIn(kRendererBackends),
                         [](const ::testing::TestParamInfo<RendererBackend>& backend) {
                           return std::string(to_string(backend.param));
                         });

// Validation happens in Renderer, once for every backend: each bad argument throws
// std::invalid_argument naming it before the backend sees it, and nothing is added or drawn.
TEST_P(RendererOnEachBackend, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  auto renderer = make();
  const MeshId quad = renderer->add_mesh(testing::make_quad(1.0), facing_camera({2, 0, 0}));
  const geometry::PinholeIntrinsics K = geometry::PinholeIntrinsics::from_horizontal_fov(64, 48, 1.0);
  const Posed X_WC = camera_at({0, 0, 0}, {1, 0, 0});
  const auto at = [](Eigen::Vector3d p) { return geometry::make_pose(Eigen::Matrix3d::Identity(), p); };
  const auto mesh_with = [](auto change) {
    io::TriangleMesh m = testing::make_quad(1.0);
    change(m);
    return m;
  };
  const auto K_with = [&](auto change) {
    geometry::PinholeIntrinsics k = K;
    change(k);
    return k;
  };
  const auto params_with = [](auto change) {
    RendererParams p;
    change(p);
    return p;
  };
  const float nanf = std::numeric_limits<float>::quiet_NaN();
  vbic::testing::expect_all_rejected({
      {"empty mesh", [&] { (void)renderer->add_mesh(io::TriangleMesh{}); }, "no vertices"},
      {"NaN position", [&] { (void)renderer->add_mesh(mesh_with([&](auto& m) { m.positions[2].x() = nanf; })); }, "non-finite"},
      {"position 1e30", [&] { (void)renderer->add_mesh(mesh_with([](auto& m) { m.positions[1].y() = 1e30f; })); }, "1e6"},
      {"index 4", [&] { (void)renderer->add_mesh(mesh_with([](auto& m) { m.triangles[1][2] = 4; })); }, "triangle 1"},
      {"mesh pose NaN", [&] { (void)renderer->add_mesh(testing::make_quad(1.0), at({kNaN, 0, 0})); }, "X_WT"},
      {"mesh pose 1e300", [&] { (void)renderer->add_mesh(testing::make_quad(1.0), at({kHuge, 0, 0})); }, "X_WT"},
      {"set_pose of id 7", [&] { renderer->set_pose(MeshId{7}, Posed::Identity()); }, "unknown mesh id 7"},
      {"set_pose inf", [&] { renderer->set_pose(quad, at({0, kInf, 0})); }, "X_WT"},
      {"set_pose 1e300", [&] { renderer->set_pose(quad, at({0, 0, kHuge})); }, "X_WT"},
      {"set_visible of id -1", [&] { renderer->set_visible(MeshId{-1}, true); }, "unknown mesh id -1"},
      {"background NaN", [&] { renderer->set_background({nanf, 0, 0}); }, "background"},
      {"background 2", [&] { renderer->set_background({0, 2, 0}); }, "background"},
      {"light direction zero", [&] { renderer->set_light(DirectionalLight{Eigen::Vector3d::Zero()}); }, "direction_W"},
      {"light direction NaN", [&] { renderer->set_light(DirectionalLight{{kNaN, 0, -1}}); }, "direction_W"},
      {"light direction 1e300", [&] { renderer->set_light(DirectionalLight{{0, 0, -kHuge}}); }, "direction_W"},
      {"light colour -1", [&] { renderer->set_light(DirectionalLight{{0, 0, -1}, {-1, 0, 0}}); }, "diffuse_rgb"},
      {"intrinsics width 0", [&] { (void)renderer->render(K_with([](auto& k) { k.width = 0; }), X_WC); }, "width"},
      {"intrinsics fx NaN", [&] { (void)renderer->render(K_with([&](auto& k) { k.fx = kNaN; }), X_WC); }, "fx"},
      {"image 10000 x 10000 (> 2^26 pixels)", [&] {
         (void)renderer->render(K_with([](auto& k) { k.width = 10000; k.height = 10000; }), X_WC);
       }, "pixels"},
      {"image 2^31-1 wide", [&] { (void)renderer->render(K_with([](auto& k) { k.width = 2147483647; k.height = 1; }), X_WC); }, "16384"},
      {"camera NaN", [&] { (void)renderer->render(K, at({kNaN, 0, 0})); }, "X_WC"},
      {"camera 1e300", [&] { (void)renderer->render(K, at({kHuge, 0, 0})); }, "X_WC"},
      {"clip NaN", [&] { (void)renderer->render(K, X_WC, {kNaN, 10.0}); }, "clip"},
      {"clip near 0", [&] { (void)renderer->render(K, X_WC, {0.0, 10.0}); }, "clip"},
      {"clip far inf", [&] { (void)renderer->render(K, X_WC, {0.05, kInf}); }, "clip"},
      {"clip far 1e300", [&] { (void)renderer->render(K, X_WC, {0.05, kHuge}); }, "clip"},
      {"clip near 1e-300", [&] { (void)renderer->render(K, X_WC, {1e-300, 10.0}); }, "clip"},
      {"clip near > far", [&] { (void)renderer->render(K, X_WC, {2.0, 1.0}); }, "clip"},
      {"params anisotropy NaN", [&] { (void)make(params_with([&](auto& p) { p.max_anisotropy = nanf; })); }, "max_anisotropy"},
      {"params anisotropy 0", [&] { (void)make(params_with([](auto& p) { p.max_anisotropy = 0.0f; })); }, "max_anisotropy"},
      {"params background inf", [&] {
         (void)make(params_with([](auto& p) { p.background_rgb.z() = std::numeric_limits<float>::infinity(); }));
       }, "background_rgb"},
      {"params light 1e300", [&] { (void)make(params_with([&](auto& p) { p.light.direction_W = {kHuge, 0, 0}; })); }, "direction_W"},
  });
  EXPECT_EQ(renderer->mesh_count(), 1);
  // The bounds themselves are fine.
  EXPECT_NO_THROW((void)renderer->render(K, X_WC, {1e-6, 1e6}));
  EXPECT_NO_THROW(renderer->set_pose(quad, at({geometry::kMaxCoordinate_m, 0, 0})));
}

}  // namespace
}  // namespace vbic::render
