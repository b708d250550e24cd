// Speed of the OSMesa renderer: one 640 × 480 colour + depth view of a ~100 k-triangle sphere
// with a 2048² mipmapped texture, its parts (colour only, empty scene = clear + readback), and
// the simulated stereo pair and RGB-D frame. llvmpipe uses LP_NUM_THREADS rasterizer threads
// (default: all CPUs), so numbers depend on the machine's load.
#include "vbic/render/camera_rig.hpp"
#include "vbic/render/osmesa_renderer.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <numbers>

namespace {

using namespace vbic;

// A UV sphere of radius r: 2 · slices · (stacks − 1) triangles, uv = (longitude, latitude).
io::TriangleMesh make_sphere(double r, int slices, int stacks) {
  io::TriangleMesh mesh;
  for (int j = 0; j <= stacks; ++j) {
    const double theta = std::numbers::pi * j / stacks;  // from the north pole
    for (int i = 0; i <= slices; ++i) {
      const double phi = 2.0 * std::numbers::pi * i / slices;
      const Eigen::Vector3d n(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
      mesh.positions.push_back((r * n).cast<float>());
      mesh.normals.push_back(n.cast<float>());
      mesh.uvs.emplace_back(static_cast<float>(i) / slices, 1.0f - static_cast<float>(j) / stacks);
    }
  }
  const int row = slices + 1;
  for (int j = 0; j < stacks; ++j) {
    for (int i = 0; i < slices; ++i) {
      const int a = j * row + i, b = a + 1, c = a + row, d = c + 1;
      if (j > 0) mesh.triangles.emplace_back(a, c, b);           // none at the north pole
      if (j < stacks - 1) mesh.triangles.emplace_back(b, c, d);  // none at the south pole
    }
  }
  return mesh;
}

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

geometry::PinholeIntrinsics vga() { return geometry::PinholeIntrinsics::from_horizontal_fov(640, 480, 1.2112585); }
geometry::Posed camera() { return geometry::look_at_camera_pose({-1.2, 0.3, 0.4}, Eigen::Vector3d::Zero()); }

// Renderer with the sphere, made once per process (the texture upload and mipmaps take time).
render::Renderer& sphere_scene(float max_anisotropy, bool cull = false) {
  static std::unique_ptr<render::Renderer> renderers[4];
  auto& r = renderers[(max_anisotropy > 1.0f ? 1 : 0) + (cull ? 2 : 0)];
  if (!r) {
    render::RendererParams params;
    params.max_anisotropy = max_anisotropy;
    params.cull_back_faces = cull;
    params.background_rgb = Eigen::Vector3f(0.1f, 0.1f, 0.1f);
    r = render::make_osmesa_renderer(params);
    io::TriangleMesh sphere = make_sphere(0.5, 256, 201);
    sphere.texture = make_texture(2048);
    (void)r->add_mesh(sphere);
  }
  return *r;
}

// Args: max anisotropy, back-face culling.
void BM_ColourAndDepth(benchmark::State& state) {
  render::Renderer& r = sphere_scene(static_cast<float>(state.range(0)), state.range(1) != 0);
  for (auto _ : state) benchmark::DoNotOptimize(r.render(vga(), camera()));
  state.SetLabel("640x480 colour + depth, 100k triangles, anisotropy " + std::to_string(state.range(0)) +
                 (state.range(1) != 0 ? ", back faces culled" : ""));
}
BENCHMARK(BM_ColourAndDepth)->Args({8, 0})->Args({1, 0})->Args({8, 1})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ColourOnly(benchmark::State& state) {
  render::Renderer& r = sphere_scene(8.0f);
  for (auto _ : state) benchmark::DoNotOptimize(r.render(vga(), camera(), {}, render::RenderOutputs::colour_only));
}
BENCHMARK(BM_ColourOnly)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EmptySceneClearAndReadback(benchmark::State& state) {
  static auto r = render::make_osmesa_renderer();
  for (auto _ : state) benchmark::DoNotOptimize(r->render(vga(), camera()));
}
BENCHMARK(BM_EmptySceneClearAndReadback)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_StereoPair(benchmark::State& state) {
  render::CameraRigParams params;
  params.intrinsics = vga();
  render::CameraRig rig(sphere_scene(8.0f), params);
  for (auto _ : state) benchmark::DoNotOptimize(rig.render_stereo(camera()));
}
BENCHMARK(BM_StereoPair)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RgbdFrameWithDepthNoise(benchmark::State& state) {
  render::CameraRigParams params;
  params.intrinsics = vga();
  render::CameraRig rig(sphere_scene(8.0f), params);
  for (auto _ : state) benchmark::DoNotOptimize(rig.render_rgbd(camera()));
}
BENCHMARK(BM_RgbdFrameWithDepthNoise)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
