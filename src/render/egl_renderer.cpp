// The surfaceless EGL backend: an EGL desktop-OpenGL context with no surface at all (GlScene
// draws into its own framebuffer object), on Mesa's surfaceless platform.
#include "vbic/render/egl_renderer.hpp"

#include "gl_scene.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <string>

namespace vbic::render {
namespace {

std::string egl_error_name(EGLint code) {
  switch (code) {
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    default: {
      char hex[16];
      std::snprintf(hex, sizeof hex, "0x%04x", static_cast<unsigned>(code));
      return hex;
    }
  }
}

[[noreturn]] void fail(const std::string& call) {
  throw std::runtime_error("EGL renderer: " + call + " failed (" + egl_error_name(eglGetError()) + ")");
}

bool has_word(const char* list, const std::string& word) {
  if (list == nullptr) return false;
  const std::string all = std::string(" ") + list + " ";
  return all.find(" " + word + " ") != std::string::npos;
}

// EGL displays are process-wide and not reference counted (eglTerminate ends every user's),
// so the renderers count their uses of the one surfaceless display here.
class SurfacelessDisplay {
 public:
  static EGLDisplay acquire() {
    const std::lock_guard lock(mutex());
    State& s = state();
    if (s.users == 0) {
      if (!has_word(eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS), "EGL_MESA_platform_surfaceless")) {
        throw std::runtime_error(
            "EGL renderer: this EGL has no EGL_MESA_platform_surfaceless (Mesa's libEGL is needed: Debian package "
            "libegl-mesa0)");
      }
      const auto get_platform_display =
          reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
      if (get_platform_display == nullptr) fail("eglGetProcAddress(eglGetPlatformDisplayEXT)");
      s.display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
      if (s.display == EGL_NO_DISPLAY) fail("eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA)");
      EGLint major = 0, minor = 0;
      if (eglInitialize(s.display, &major, &minor) != EGL_TRUE) fail("eglInitialize");
      if (!has_word(eglQueryString(s.display, EGL_EXTENSIONS), "EGL_KHR_surfaceless_context") ||
          !has_word(eglQueryString(s.display, EGL_EXTENSIONS), "EGL_KHR_no_config_context")) {
        eglTerminate(s.display);
        throw std::runtime_error(
            "EGL renderer: the surfaceless display lacks EGL_KHR_surfaceless_context or EGL_KHR_no_config_context");
      }
    }
    ++s.users;
    return s.display;
  }
  static void release() {
    const std::lock_guard lock(mutex());
    State& s = state();
    if (--s.users == 0) {
      eglTerminate(s.display);
      eglReleaseThread();
    }
  }

 private:
  struct State {
    EGLDisplay display = EGL_NO_DISPLAY;
    int users = 0;
  };
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static State& state() {
    static State s;
    return s;
  }
};

detail::GlProc egl_get_proc(const char* name) { return reinterpret_cast<detail::GlProc>(eglGetProcAddress(name)); }

class EglRenderer final : public Renderer {
 public:
  explicit EglRenderer(const RendererParams& params) : display_(SurfacelessDisplay::acquire()) {
    try {
      if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) fail("eglBindAPI(EGL_OPENGL_API)");
      // No attributes: a compatibility-profile context, which the fixed-function pipeline needs.
      context_ = eglCreateContext(display_, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, nullptr);
      if (context_ == EGL_NO_CONTEXT) fail("eglCreateContext(desktop OpenGL, no config)");
      const std::lock_guard lock(mutex_);
      const Current current(*this);
      scene_ = std::make_unique<detail::GlScene>(&egl_get_proc, params);
      description_ = "EGL (surfaceless): " + scene_->driver_description();
    } catch (...) {
      if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
      SurfacelessDisplay::release();
      throw;
    }
  }

  ~EglRenderer() override {
    {
      const std::lock_guard lock(mutex_);
      try {
        const Current current(*this);
        scene_.reset();
      } catch (...) {
        scene_.reset();  // not current: destroying the context frees the GL objects
      }
    }
    eglDestroyContext(display_, context_);
    SurfacelessDisplay::release();
  }
  EglRenderer(const EglRenderer&) = delete;
  EglRenderer& operator=(const EglRenderer&) = delete;

  [[nodiscard]] std::string description() const override { return description_; }

 protected:
  void do_add_mesh(const io::TriangleMesh& mesh, const geometry::Posed& X_WT) override {
    const std::lock_guard lock(mutex_);
    const Current current(*this);
    scene_->add_mesh(mesh, X_WT);
  }
  void do_set_pose(int id, const geometry::Posed& X_WT) override {
    const std::lock_guard lock(mutex_);
    scene_->set_pose(id, X_WT);
  }
  void do_set_visible(int id, bool visible) override {
    const std::lock_guard lock(mutex_);
    scene_->set_visible(id, visible);
  }
  void do_set_background(const Eigen::Vector3f& rgb) override {
    const std::lock_guard lock(mutex_);
    scene_->set_background(rgb);
  }
  void do_set_light(const DirectionalLight& light) override {
    const std::lock_guard lock(mutex_);
    scene_->set_light(light);
  }
  RenderedView do_render(const geometry::PinholeIntrinsics& K, const geometry::Posed& X_WC, const ClipRange& clip,
                         RenderOutputs outputs) override {
    const std::lock_guard lock(mutex_);
    const Current current(*this);
    RenderedView view;
    scene_->draw(K, X_WC, clip);
    scene_->read_colour(K.width, K.height, view.colour);
    if (outputs == RenderOutputs::colour_and_depth) scene_->read_depth(K.width, K.height, clip, view.depth);
    return view;
  }

 private:
  // Makes the context current on this thread for one call and releases it after, so the next
  // call may come from another thread. Requires mutex_ to be held.
  class Current {
   public:
    explicit Current(EglRenderer& r) : display_(r.display_) {
      // The bound API is per thread; a thread that never bound it would make a GLES context current.
      if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) fail("eglBindAPI(EGL_OPENGL_API)");
      if (eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, r.context_) != EGL_TRUE) fail("eglMakeCurrent");
    }
    ~Current() { eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT); }
    Current(const Current&) = delete;
    Current& operator=(const Current&) = delete;

   private:
    EGLDisplay display_;
  };

  EGLDisplay display_;
  EGLContext context_ = EGL_NO_CONTEXT;
  std::mutex mutex_;
  std::unique_ptr<detail::GlScene> scene_;
  std::string description_;
};

}  // namespace

std::unique_ptr<Renderer> make_egl_renderer(const RendererParams& params) {
  params.validate();
  return std::make_unique<EglRenderer>(params);
}

}  // namespace vbic::render
