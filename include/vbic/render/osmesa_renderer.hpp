#pragma once
/// \file
/// The OSMesa backend of Renderer: software OpenGL (Mesa's llvmpipe) into a memory buffer, no
/// display or GPU needed.
///
/// How it renders: an OSMesa RGBA context (compatibility profile; the fixed-function pipeline,
/// which llvmpipe compiles to the same code as a simple shader, or with max_anisotropy > 1 the
/// renderer's own filtering program) drawing into its own framebuffer object, RGBA8 colour and
/// 32-bit float depth, remade when the intrinsics' size changes. Meshes live in vertex/index
/// buffer objects, uploaded once; textures are mipmapped, filtered trilinearly by default. The
/// projection is the one in docs (equations.md, "Pinhole camera in OpenGL"): pixel centres at
/// integers, rows read back top first; metric depth is recovered from the depth buffer in
/// double precision.
///
/// Threads. OSMesa hands one default framebuffer to all contexts of equal size and an OSMesa
/// context is current in one thread at a time, so every call of every OSMesa renderer of the
/// process takes one process-wide mutex, makes its context current on the calling thread and
/// releases it before returning. A renderer may thus be called from any thread and several
/// renderers may be used from several threads, but their calls run one at a time (parallel
/// rendering needs another backend or another process). llvmpipe itself rasterizes with a pool
/// of worker threads per context, as many as CPUs by default; set the environment variable
/// LP_NUM_THREADS before the first renderer is made to limit them (0 = rasterize in the calling
/// thread), e.g. when simulations already run one per core.
///
/// Cost (llvmpipe, 2 cores): about 0.25–0.5 µs of CPU per drawn triangle (setup and
/// rasterization of small triangles, not vertex shading or fragments) plus 2 ms to clear and
/// read back a 640 × 480 view; anisotropic filtering (opt-in) doubles it on textured meshes;
/// back faces of closed meshes are culled (RendererParams). See docs/benchmarks.md "Rendering".
///
/// Lifetime: destroy renderers before the process exits. One held by a static object that was
/// constructed before Mesa's first use (e.g. a static container filled later) is destroyed after
/// Mesa's own exit handler, and crashes making its context current.
///
/// OSMesa is removed from Mesa 25.1 on; callers hold a Renderer and choose the backend by name
/// (renderer_backend.hpp), so the surfaceless EGL backend (egl_renderer.hpp) replaces this one
/// without touching them.

#include "vbic/render/renderer.hpp"

#include <memory>

namespace vbic::render {

/// Makes an OSMesa renderer. Throws std::invalid_argument for invalid params and
/// std::runtime_error naming the call that failed when no context can be created.
[[nodiscard]] std::unique_ptr<Renderer> make_osmesa_renderer(const RendererParams& params = {});

}  // namespace vbic::render
