// Speed of the OSMesa renderer: one 640 × 480 colour + depth view of ~100 k textured triangles
// (2048² mipmapped texture): a closed sphere (its back faces culled by default) and an open panel
// whose triangles all face the camera, at several anisotropies; its parts (colour only, empty
// scene = clear + readback), and the simulated stereo pair and RGB-D frame. llvmpipe uses
// LP_NUM_THREADS rasterizer threads (default: all CPUs), so numbers depend on the machine's load;
// LP_NUM_THREADS=0 measures the whole cost on the calling thread. Results: docs/benchmarks.md.
#include "vbic/render/camera_rig.hpp"
#include "vbic/render/renderer_backend.hpp"

#include "render/render_test_scenes.hpp"  // the render tests' sphere (tests/)

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <thread>
#include <tuple>

namespace {

using namespace vbic;

// Checker cells with a smooth colour gradient and fine stripes: detail at every mip level.
io::RgbImage make_texture(int size) {
  io::RgbImage tex{size, size, std::vector<std::uint8_t>(3 * static_cast<std::size_t>(size) * size)};
  for (int v = 0; v < size; ++v) {
    for (int u = 0; u < size; ++u) {
      const bool cell = ((u / 64) + (v / 64)) % 2 == 0;
      const bool stripe = (u / 4) % 2 == 0;
      std::uint8_t* p = tex.pixel(u, v);
      p[0] = static_cast<std::uint8_t>(cell ? 220 : 40);
      p[1] = static_cast<std::uint8_t>(255 * u / size);
      p[2] = static_cast<std::uint8_t>(stripe ? 200 : 90);
    }
  }
  return tex;
}

const float kDefaultAnisotropy = render::RendererParams{}.max_anisotropy;

geometry::PinholeIntrinsics vga() { return geometry::PinholeIntrinsics::from_horizontal_fov(640, 480, 1.2112585); }
geometry::Posed camera() { return geometry::look_at_camera_pose({-1.2, 0.3, 0.4}, Eigen::Vector3d::Zero()); }

// A flat w × h panel of 2 · n · n triangles with uvs over [0, 1]²: an open mesh (both faces
// drawn), the kind of target the simulator renders, facing +z.
io::TriangleMesh make_panel(double w, double h, int n) {
  io::TriangleMesh mesh;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      const float s = static_cast<float>(i) / n, t = static_cast<float>(j) / n;
      mesh.positions.emplace_back(static_cast<float>(w * (s - 0.5)), static_cast<float>(h * (t - 0.5)), 0.0f);
      mesh.normals.emplace_back(0.0f, 0.0f, 1.0f);
      mesh.uvs.emplace_back(s, t);
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      mesh.triangles.emplace_back(a, b, d);
      mesh.triangles.emplace_back(a, d, c);
    }
  }
  return mesh;
}

enum Mesh { kSphere = 0, kPanel = 1 };

// Renderers with one mesh, made once per process (the texture upload and mipmaps take time),
// keyed by mesh, max anisotropy, whether closed meshes may be culled, backend, a copy number
// (two copies of one scene render a stereo pair concurrently) and whether hidden runs of
// triangles are skipped (RendererParams::skip_hidden_clusters; off: the path before 2026-12-20).
render::Renderer& scene(Mesh mesh, float max_anisotropy, bool cull_closed = true,
                        render::RendererBackend backend = render::RendererBackend::osmesa, int copy = 0,
                        bool skip_clusters = true) {
  // Never destroyed: the map is made before Mesa's first use, so its destructor would run after
  // Mesa's own exit handler and make a context current in a torn-down library (a crash at exit).
  static auto& renderers = *new std::map<std::tuple<int, float, bool, int, int, bool>, std::unique_ptr<render::Renderer>>;
  auto& r = renderers[{mesh, max_anisotropy, cull_closed, static_cast<int>(backend), copy, skip_clusters}];
  if (!r) {
    render::RendererParams params;
    params.max_anisotropy = max_anisotropy;
    params.cull_closed_meshes = cull_closed;
    params.skip_hidden_clusters = skip_clusters;
    params.background_rgb = Eigen::Vector3f(0.1f, 0.1f, 0.1f);
    r = render::make_renderer(backend, params);
    // 102 400 and 100 352 triangles; the panel (1.6 × 1.2 m at 1.1 m, tilted 30°) fills the view.
    io::TriangleMesh m = mesh == kSphere ? render::testing::make_uv_sphere(0.5, 256, 201) : make_panel(1.6, 1.2, 224);
    m.texture = make_texture(2048);
    const geometry::Posed X_WT =
        mesh == kSphere ? geometry::Posed::Identity()
                        : geometry::make_pose(Eigen::AngleAxisd(std::numbers::pi / 6, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                                              Eigen::Vector3d::Zero());
    (void)r->add_mesh(m, X_WT);
  }
  return *r;
}

geometry::Posed camera_for(Mesh mesh) {
  return mesh == kSphere ? camera() : geometry::look_at_camera_pose({0.0, 0.0, 1.1}, Eigen::Vector3d::Zero(),
                                                                    Eigen::Vector3d::UnitY());
}

// Args: mesh (0 sphere, 1 open panel), max anisotropy, culling of closed meshes (0 off, 1 on),
// backend (0 OSMesa, 1 surfaceless EGL), skipping of hidden triangle runs (0 off, 1 on).
void BM_ColourAndDepth(benchmark::State& state) {
  const auto mesh = static_cast<Mesh>(state.range(0));
  const auto backend = state.range(3) == 0 ? render::RendererBackend::osmesa : render::RendererBackend::egl;
  render::Renderer& r = scene(mesh, static_cast<float>(state.range(1)), state.range(2) != 0, backend, 0, state.range(4) != 0);
  for (auto _ : state) benchmark::DoNotOptimize(r.render(vga(), camera_for(mesh)));
  state.SetLabel(std::string(to_string(backend)) + ", 640x480 colour + depth, " +
                 (mesh == kSphere ? "closed sphere" : "open panel") + " ~100k triangles, anisotropy " +
                 std::to_string(state.range(1)) + (state.range(2) == 0 ? ", no culling" : "") +
                 (state.range(4) == 0 ? ", all runs drawn" : ""));
}
BENCHMARK(BM_ColourAndDepth)
    ->Args({kSphere, 1, 1, 0, 1})
    ->Args({kSphere, 1, 1, 0, 0})
    ->Args({kSphere, 2, 1, 0, 1})
    ->Args({kSphere, 4, 1, 0, 1})
    ->Args({kSphere, 8, 1, 0, 1})
    ->Args({kSphere, 1, 0, 0, 1})
    ->Args({kSphere, 8, 0, 0, 1})
    ->Args({kPanel, 1, 1, 0, 1})
    ->Args({kPanel, 1, 1, 0, 0})
    ->Args({kPanel, 4, 1, 0, 1})
    ->Args({kPanel, 8, 1, 0, 1})
    ->Args({kSphere, 1, 1, 1, 1})
    ->Args({kSphere, 1, 1, 1, 0})
    ->Args({kSphere, 8, 1, 1, 1})
    ->Args({kPanel, 1, 1, 1, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_ColourOnly(benchmark::State& state) {
  render::Renderer& r = scene(kSphere, kDefaultAnisotropy);
  for (auto _ : state) benchmark::DoNotOptimize(r.render(vga(), camera(), {}, render::RenderOutputs::colour_only));
}
BENCHMARK(BM_ColourOnly)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EmptySceneClearAndReadback(benchmark::State& state) {
  static auto r = render::make_renderer(render::RendererBackend::osmesa);
  for (auto _ : state) benchmark::DoNotOptimize(r->render(vga(), camera()));
}
BENCHMARK(BM_EmptySceneClearAndReadback)->Unit(benchmark::kMillisecond)->UseRealTime();

// Arg: skipping of hidden triangle runs (0 off, 1 on).
void BM_StereoPair(benchmark::State& state) {
  render::CameraRigParams params;
  params.intrinsics = vga();
  render::CameraRig rig(scene(kSphere, kDefaultAnisotropy, true, render::RendererBackend::osmesa, 0, state.range(0) != 0), params);
  for (auto _ : state) benchmark::DoNotOptimize(rig.render_stereo(camera()));
}
BENCHMARK(BM_StereoPair)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same stereo pair from two EGL renderers of the scene, left and right drawn at the same time
// in two threads (OSMesa serializes its renderers; EGL contexts do not wait for each other).
void BM_StereoPairConcurrentEgl(benchmark::State& state) {
  render::Renderer& left = scene(kSphere, kDefaultAnisotropy, true, render::RendererBackend::egl, 0);
  render::Renderer& right = scene(kSphere, kDefaultAnisotropy, true, render::RendererBackend::egl, 1);
  const geometry::Posed X_WL = camera();
  geometry::Posed X_WR = X_WL;
  X_WR.translation() += X_WL.linear().col(0) * 0.061;
  for (auto _ : state) {
    render::RenderedView right_view;
    std::thread t([&] { right_view = right.render(vga(), X_WR, {}, render::RenderOutputs::colour_only); });
    benchmark::DoNotOptimize(left.render(vga(), X_WL));
    t.join();
    benchmark::DoNotOptimize(right_view);
  }
}
BENCHMARK(BM_StereoPairConcurrentEgl)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RgbdFrameWithDepthNoise(benchmark::State& state) {
  render::CameraRigParams params;
  params.intrinsics = vga();
  render::CameraRig rig(scene(kSphere, kDefaultAnisotropy), params);
  for (auto _ : state) benchmark::DoNotOptimize(rig.render_rgbd(camera()));
}
BENCHMARK(BM_RgbdFrameWithDepthNoise)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
