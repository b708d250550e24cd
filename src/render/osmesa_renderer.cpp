// The OSMesa backend: an OSMesa context hosting a GlScene that draws into its own framebuffer
// object. OSMesa's default framebuffer (1 × 1 here) is only needed to make the context current.
#include "vbic/render/osmesa_renderer.hpp"

#include "gl_scene.hpp"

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

class OsMesaRenderer final : public Renderer {
 public:
  explicit OsMesaRenderer(const RendererParams& params) {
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
    const Current current(*this);
    scene_ = std::make_unique<detail::GlScene>(&OSMesaGetProcAddress, params);
    description_ = "OSMesa: " + scene_->driver_description();
  }

  ~OsMesaRenderer() override {
    // GL objects are deleted with the context current; the context itself goes last.
    const std::lock_guard lock(osmesa_mutex());
    try {
      const Current current(*this);
      scene_.reset();
    } catch (...) {
      // Not current: the GL deletes are no-ops and destroying the context frees the objects.
      scene_.reset();
    }
  }
  OsMesaRenderer(const OsMesaRenderer&) = delete;
  OsMesaRenderer& operator=(const OsMesaRenderer&) = delete;

  [[nodiscard]] std::string description() const override { return description_; }

 protected:
  void do_add_mesh(const io::TriangleMesh& mesh, const geometry::Posed& X_WT) override {
    const std::lock_guard lock(osmesa_mutex());
    const Current current(*this);
    scene_->add_mesh(mesh, X_WT);
  }
  // State changes touch no GL object; they take effect in the next render().
  void do_set_pose(int id, const geometry::Posed& X_WT) override {
    const std::lock_guard lock(osmesa_mutex());
    scene_->set_pose(id, X_WT);
  }
  void do_set_visible(int id, bool visible) override {
    const std::lock_guard lock(osmesa_mutex());
    scene_->set_visible(id, visible);
  }
  void do_set_background(const Eigen::Vector3f& rgb) override {
    const std::lock_guard lock(osmesa_mutex());
    scene_->set_background(rgb);
  }
  void do_set_light(const DirectionalLight& light) override {
    const std::lock_guard lock(osmesa_mutex());
    scene_->set_light(light);
  }

  RenderedView do_render(const geometry::PinholeIntrinsics& K, const geometry::Posed& X_WC, const ClipRange& clip,
                         RenderOutputs outputs) override {
    const std::lock_guard lock(osmesa_mutex());
    const Current current(*this);
    RenderedView view;
    scene_->draw(K, X_WC, clip);
    scene_->read_colour(K.width, K.height, view.colour);
    if (outputs == RenderOutputs::colour_and_depth) scene_->read_depth(K.width, K.height, clip, view.depth);
    return view;
  }

 private:
  // Makes the context current on this thread for one call and releases it after, so the next
  // call may come from another thread. Requires osmesa_mutex() to be held.
  class Current {
   public:
    explicit Current(OsMesaRenderer& r) {
      if (!OSMesaMakeCurrent(r.context_.get(), r.default_buffer_.data(), GL_UNSIGNED_BYTE, 1, 1)) {
        throw std::runtime_error("OSMesa renderer: OSMesaMakeCurrent failed");
      }
    }
    ~Current() { OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0); }
    Current(const Current&) = delete;
    Current& operator=(const Current&) = delete;
  };

  ContextPtr context_;
  std::array<GLubyte, 4> default_buffer_{};  // the 1 × 1 RGBA buffer OSMesa insists on
  std::unique_ptr<detail::GlScene> scene_;
  std::string description_;
};

}  // namespace

std::unique_ptr<Renderer> make_osmesa_renderer(const RendererParams& params) {
  params.validate();
  return std::make_unique<OsMesaRenderer>(params);
}

}  // namespace vbic::render
