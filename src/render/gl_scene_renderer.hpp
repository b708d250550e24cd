#pragma once
// The Renderer hooks of every OpenGL backend, over a GlScene. A backend supplies how calls are
// serialized (mutex()) and how its context is made current on the calling thread and released
// (make_current(), release_current()); this class holds the scene and does the rest.

#include "gl_scene.hpp"
#include "vbic/render/renderer.hpp"

#include <memory>
#include <mutex>
#include <string>

namespace vbic::render::detail {

class GlSceneRenderer : public Renderer {
 public:
  [[nodiscard]] std::string description() const override { return description_; }

 protected:
  GlSceneRenderer() = default;
  ~GlSceneRenderer() override = default;

  /// Held for every call; the OSMesa backend shares one across the process.
  [[nodiscard]] virtual std::mutex& mutex() = 0;
  /// Makes the context current on this thread (throws naming the failing call), and releases it.
  virtual void make_current() = 0;
  virtual void release_current() noexcept = 0;

  /// Makes the scene (to be called by the backend's constructor, once its context exists) and the
  /// description "<backend>: <driver>".
  void make_scene(GlGetProc get_proc, const RendererParams& params, const std::string& backend_name) {
    const std::lock_guard lock(mutex());
    const Current current(*this);
    scene_ = std::make_unique<GlScene>(get_proc, params);
    description_ = backend_name + ": " + scene_->driver_description();
  }
  /// Deletes the scene's GL objects with the context current (to be called by the backend's
  /// destructor, before its context goes); if it cannot be made current, destroying the context
  /// frees them.
  void destroy_scene() noexcept {
    const std::lock_guard lock(mutex());
    try {
      const Current current(*this);
      scene_.reset();
    } catch (...) {
      scene_.reset();
    }
  }

  void do_add_mesh(const io::TriangleMesh& mesh, const geometry::Posed& X_WT) final {
    const std::lock_guard lock(mutex());
    const Current current(*this);
    scene_->add_mesh(mesh, X_WT);
  }
  // State changes touch no GL object; they take effect in the next render().
  void do_set_pose(int id, const geometry::Posed& X_WT) final {
    const std::lock_guard lock(mutex());
    scene_->set_pose(id, X_WT);
  }
  void do_set_visible(int id, bool visible) final {
    const std::lock_guard lock(mutex());
    scene_->set_visible(id, visible);
  }
  void do_set_background(const Eigen::Vector3f& rgb) final {
    const std::lock_guard lock(mutex());
    scene_->set_background(rgb);
  }
  void do_set_light(const DirectionalLight& light) final {
    const std::lock_guard lock(mutex());
    scene_->set_light(light);
  }
  RenderedView do_render(const geometry::PinholeIntrinsics& K, const geometry::Posed& X_WC, const ClipRange& clip,
                         RenderOutputs outputs) final {
    const std::lock_guard lock(mutex());
    const Current current(*this);
    RenderedView view;
    scene_->draw(K, X_WC, clip);
    scene_->read_colour(K.width, K.height, view.colour);
    if (outputs == RenderOutputs::colour_and_depth) scene_->read_depth(K.width, K.height, clip, view.depth);
    return view;
  }

 private:
  // The context current for one call and released after, so the next call may come from another
  // thread. Requires mutex() to be held.
  class Current {
   public:
    explicit Current(GlSceneRenderer& r) : r_(r) { r_.make_current(); }
    ~Current() { r_.release_current(); }
    Current(const Current&) = delete;
    Current& operator=(const Current&) = delete;

   private:
    GlSceneRenderer& r_;
  };

  std::unique_ptr<GlScene> scene_;
  std::string description_;
};

}  // namespace vbic::render::detail
