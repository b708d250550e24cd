// The surfaceless EGL backend: an EGL desktop-OpenGL context with no surface at all (GlScene
// draws into its own framebuffer object), on Mesa's surfaceless platform.
#include "vbic/render/egl_renderer.hpp"

#include "gl_scene_renderer.hpp"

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

class EglRenderer final : public detail::GlSceneRenderer {
 public:
  explicit EglRenderer(const RendererParams& params) : display_(SurfacelessDisplay::acquire()) {
    try {
      if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) fail("eglBindAPI(EGL_OPENGL_API)");
      // No attributes: a compatibility-profile context, which the fixed-function pipeline needs.
      context_ = eglCreateContext(display_, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, nullptr);
      if (context_ == EGL_NO_CONTEXT) fail("eglCreateContext(desktop OpenGL, no config)");
      make_scene(&egl_get_proc, params, "EGL (surfaceless)");
    } catch (...) {
      if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
      SurfacelessDisplay::release();
      throw;
    }
  }
  ~EglRenderer() override {
    destroy_scene();
    eglDestroyContext(display_, context_);
    SurfacelessDisplay::release();
  }
  EglRenderer(const EglRenderer&) = delete;
  EglRenderer& operator=(const EglRenderer&) = delete;

 protected:
  std::mutex& mutex() override { return mutex_; }
  void make_current() override {
    // The bound API is per thread; a thread that never bound it would make a GLES context current.
    if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) fail("eglBindAPI(EGL_OPENGL_API)");
    if (eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) != EGL_TRUE) fail("eglMakeCurrent");
  }
  void release_current() noexcept override { eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT); }

 private:
  EGLDisplay display_;
  EGLContext context_ = EGL_NO_CONTEXT;
  std::mutex mutex_;  // this renderer's calls one at a time; other EGL renderers do not wait
};

}  // namespace

std::unique_ptr<Renderer> make_egl_renderer(const RendererParams& params) {
  params.validate();
  return std::make_unique<EglRenderer>(params);
}

}  // namespace vbic::render
