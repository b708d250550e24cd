// The OSMesa backend: an OSMesa context hosting a GlScene that draws into its own framebuffer
// object. OSMesa's default framebuffer (1 × 1 here) is only needed to make the context current.
#include "vbic/render/osmesa_renderer.hpp"

#include "gl_scene_renderer.hpp"

#include <GL/osmesa.h>

#include <array>
#include <mutex>
#include <stdexcept>
#include <type_traits>

namespace vbic::render {
namespace {

// OSMesa keeps a process-wide list of default framebuffers and hands the same one to every
// context of equal format and size, and flushes into it when a context is released: renderers
// must not run concurrently. This lock serializes every OSMesa renderer of the process.
std::mutex& osmesa_mutex() {
  static std::mutex m;
  return m;
}

struct ContextDeleter {
  void operator()(std::remove_pointer_t<OSMesaContext>* context) const { OSMesaDestroyContext(context); }
};
using ContextPtr = std::unique_ptr<std::remove_pointer_t<OSMesaContext>, ContextDeleter>;

class OsMesaRenderer final : public detail::GlSceneRenderer {
 public:
  explicit OsMesaRenderer(const RendererParams& params) {
    {
      const std::lock_guard lock(osmesa_mutex());
      // RGBA, 24-bit depth (unused: we draw into our own framebuffer), no stencil or accumulation,
      // compatibility profile for the fixed-function pipeline.
      const int attributes[] = {OSMESA_FORMAT,       OSMESA_RGBA, OSMESA_DEPTH_BITS,  24, OSMESA_STENCIL_BITS, 0,
                                OSMESA_ACCUM_BITS,   0,           OSMESA_PROFILE,     OSMESA_COMPAT_PROFILE,
                                0};
      context_.reset(OSMesaCreateContextAttribs(attributes, nullptr));
      if (!context_) {
        context_.reset(OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr));
        if (!context_) throw std::runtime_error("OSMesa renderer: OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0) failed");
      }
    }
    make_scene(&OSMesaGetProcAddress, params, "OSMesa");
  }
  // GL objects are deleted with the context current; the context itself goes last.
  ~OsMesaRenderer() override { destroy_scene(); }
  OsMesaRenderer(const OsMesaRenderer&) = delete;
  OsMesaRenderer& operator=(const OsMesaRenderer&) = delete;

 protected:
  std::mutex& mutex() override { return osmesa_mutex(); }
  void make_current() override {
    if (!OSMesaMakeCurrent(context_.get(), default_buffer_.data(), GL_UNSIGNED_BYTE, 1, 1)) {
      throw std::runtime_error("OSMesa renderer: OSMesaMakeCurrent failed");
    }
  }
  void release_current() noexcept override { OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0); }

 private:
  ContextPtr context_;
  std::array<GLubyte, 4> default_buffer_{};  // the 1 × 1 RGBA buffer OSMesa insists on
};

}  // namespace

std::unique_ptr<Renderer> make_osmesa_renderer(const RendererParams& params) {
  params.validate();
  return std::make_unique<OsMesaRenderer>(params);
}

}  // namespace vbic::render
