#pragma once
// The OpenGL half of a renderer, independent of how the context was made (OSMesa or
// surfaceless EGL): mesh buffers and textures, drawing, readback and depth conversion.
// Every member function requires the owning context to be current on the calling thread.

#include "triangle_clusters.hpp"
#include "vbic/render/renderer.hpp"

#include <GL/gl.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace vbic::render::detail {

/// A function pointer as returned by OSMesaGetProcAddress / eglGetProcAddress.
using GlProc = void (*)();
using GlGetProc = GlProc (*)(const char* name);

/// The 4×4 projection of equations.md for intrinsics K and the clip range, column-major as GL
/// wants it. It maps GL eye coordinates (x right, y up, z backward) to clip coordinates.
Eigen::Matrix4d projection_matrix(const geometry::PinholeIntrinsics& K, const ClipRange& clip);

/// True when every edge of `mesh` (vertices welded to a grid of 1e-6 of its size, degenerate
/// triangles ignored) is shared by exactly two triangles that traverse it in opposite directions: a
/// closed, consistently wound surface, whose back faces a camera outside it cannot see.
bool is_closed_surface(const io::TriangleMesh& mesh);

/// Metric Z (metres) from a depth-buffer value z_b ∈ [0, 1) (equations.md); 0 for z_b ≥ 1.
double metric_depth(double z_b, const ClipRange& clip);

class GlScene {
 public:
  GlScene(GlGetProc get_proc, const RendererParams& params);
  ~GlScene();
  GlScene(const GlScene&) = delete;
  GlScene& operator=(const GlScene&) = delete;

  void add_mesh(const io::TriangleMesh& mesh, const geometry::Posed& X_WT);
  void set_pose(int id, const geometry::Posed& X_WT) { meshes_[static_cast<std::size_t>(id)].X_WT = X_WT; }
  void set_visible(int id, bool visible) { meshes_[static_cast<std::size_t>(id)].visible = visible; }
  void set_background(const Eigen::Vector3f& rgb) { background_rgb_ = rgb; }
  void set_light(const DirectionalLight& light) { light_ = light; }

  /// Draws into this scene's framebuffer object, (re)made at K.width × K.height when needed.
  void draw(const geometry::PinholeIntrinsics& K, const geometry::Posed& X_WC, const ClipRange& clip);
  /// Reads the last drawn frame (same size as drawn), rows top first.
  void read_colour(int width, int height, io::RgbImage& out);
  void read_depth(int width, int height, const ClipRange& clip, io::DepthImage& out);

  [[nodiscard]] std::string driver_description() const;

 private:
  struct GpuMesh {
    GLuint vertex_buffer = 0;
    GLuint index_buffer = 0;
    GLuint texture = 0;  // 0: untextured
    int texture_width = 0, texture_height = 0;
    GLsizei index_count = 0;
    Eigen::Vector3f diffuse_rgb;
    bool closed = false;        // watertight and consistently wound: back faces hide behind front ones
    Eigen::Vector3f box_min_T;  // bounding box in T, to tell whether the camera may be inside
    Eigen::Vector3f box_max_T;
    geometry::Posed X_WT;
    bool visible = true;
    std::vector<TriangleCluster> clusters;  // empty: always drawn whole
    double extent_m = 0.0;                  // the largest |coordinate| of a vertex in T
  };
  struct Functions;  // GL ≥ 1.5 entry points, loaded once

  void upload(const io::TriangleMesh& mesh, const std::vector<float>& vertices, bool textured, GpuMesh& gpu);
  void release(const GpuMesh& gpu);
  void ensure_framebuffer(int width, int height);
  void release_framebuffer();
  void upload_texture(const io::RgbImage& texture, GpuMesh& gpu);
  void throw_on_gl_error(const char* during) const;
  // Draws the mesh's runs of triangles that the view may see, as few index ranges as possible.
  void draw_visible_clusters(const GpuMesh& m, const geometry::PinholeIntrinsics& K, const geometry::Posed& X_WC,
                             const ClipRange& clip, bool back_faces_culled);
  void make_anisotropic_program();

  std::unique_ptr<Functions> gl_;
  bool pack_invert_ = false;      // GL_MESA_pack_invert: rows come back top first for free
  float max_anisotropy_ = 1.0f;   // probes per pixel at most (1: the fixed-function pipeline)
  // The shader program that filters anisotropically with a bounded number of probes (0: none).
  GLuint program_ = 0;
  GLint uniform_textured_ = -1, uniform_texture_size_ = -1, uniform_max_probes_ = -1, uniform_texture_ = -1;
  bool mipmaps_ = true;
  bool cull_all_ = false;         // RendererParams::cull_back_faces
  bool cull_closed_ = true;       // RendererParams::cull_closed_meshes
  bool skip_clusters_ = true;     // RendererParams::skip_hidden_clusters
  Eigen::Vector3f background_rgb_;
  DirectionalLight light_;
  std::vector<GpuMesh> meshes_;
  GLuint framebuffer_ = 0;
  GLuint colour_buffer_ = 0;
  GLuint depth_buffer_ = 0;
  int fb_width_ = 0;
  int fb_height_ = 0;
  std::vector<float> depth_scratch_;
  std::vector<GLsizei> range_counts_;        // index ranges of one glMultiDrawElements
  std::vector<const void*> range_offsets_;
};

}  // namespace vbic::render::detail
