#pragma once
/// \file
/// Off-screen rendering of textured triangle meshes through a pinhole camera: the interface.
///
/// A Renderer holds a scene of meshes, each with a world pose X_WT that may change between
/// frames (a robot model, a moving target), a background colour and one directional light. It
/// renders a colour image and a metric depth image for a camera C at X_WC with intrinsics K
/// (geometry/pinhole_camera.hpp: x_C right, y_C down, z_C forward; pixel centres at integer
/// (u, v), rows top first). No graphics API type appears here: backends (OSMesa, surfaceless
/// EGL) implement the protected hooks and are made by a factory: make_osmesa_renderer(),
/// make_egl_renderer(), or make_renderer() by name (renderer_backend.hpp).
///
/// Validation happens here, once, for every backend: a bad mesh, id, pose, intrinsics or clip
/// range throws std::invalid_argument naming what is wrong; backend failures (a context that
/// cannot be created, a texture too large) throw std::runtime_error.
///
/// Thread-safety: each backend documents its own; the OSMesa one serializes the calls of all its
/// renderers, the EGL one only each renderer's own.

#include "vbic/geometry/pinhole_camera.hpp"
#include "vbic/geometry/se3.hpp"
#include "vbic/io/image.hpp"
#include "vbic/io/triangle_mesh.hpp"

#include <Eigen/Core>

#include <string>

namespace vbic::render {

/// Handle of a mesh in one Renderer (its index in the order of add_mesh()).
struct MeshId {
  int value = -1;
  friend bool operator==(MeshId, MeshId) = default;
};

/// One directional light, fixed in the world, plus ambient light; Lambertian shading,
/// colour = albedo · (ambient + diffuse · max(0, n·l)), clamped to 1. Both faces of a triangle
/// are lit (the normal is flipped for the back face). ambient = 1, diffuse = 0 renders the
/// albedo unshaded, which is what marker tests want.
struct DirectionalLight {
  Eigen::Vector3d direction_W = Eigen::Vector3d(0.3, 0.2, -1.0);  ///< where the light travels; any length > 0
  Eigen::Vector3f diffuse_rgb = Eigen::Vector3f::Constant(0.7f);   ///< [0, 1]
  Eigen::Vector3f ambient_rgb = Eigen::Vector3f::Constant(0.3f);   ///< [0, 1]
};

/// Settings shared by every backend.
struct RendererParams {
  /// Trilinear mipmapping keeps distant texture from aliasing; anisotropic filtering on top
  /// keeps grazing texture sharp, as a real camera's pixel integrating its footprint does.
  /// `max_anisotropy` bounds the trilinear probes per pixel (1 disables it; clamped to 16). It is
  /// the renderer's own filter (a GLSL program: the footprint split along its major axis), not
  /// the driver's: llvmpipe's GL_EXT_texture_filter_anisotropic was seen to stall for minutes
  /// on some views. What 8 buys: RMS error to a supersampled reference 14.1 → 1.6 grey levels
  /// at 70°–87° incidence, 2.9 → 0.8 at 13°–67° (tests/render/renderer_test.cpp). What it
  /// costs: about twice a view at 1 on llvmpipe, whose per-pixel sampling is slow, so a view no
  /// longer renders at 60 fps (docs/benchmarks.md "Rendering"). The default is 1 because the
  /// feature mapper does as well on trilinear images (the six bundled-target scans of
  /// tests/perception: ATE and map accuracy within each other's run-to-run spread, measured both
  /// ways); choose 8 where the images themselves are the product.
  bool mipmaps = true;
  float max_anisotropy = 1.0f;
  /// Skip triangles seen from behind on every mesh. Only for closed meshes (an open scan seen
  /// from its back would vanish); cull_closed_meshes does it where it is safe.
  bool cull_back_faces = false;
  /// Skip triangles seen from behind on closed meshes (every edge, vertices welded by position,
  /// shared by two triangles wound oppositely) while the camera is outside the mesh's bounding
  /// box by more than the near plane reaches. There the back faces are hidden behind front faces,
  /// so the image is the same (but for a rare silhouette pixel where a back face ties in depth
  /// with the front face it meets), and a closed mesh costs about half on llvmpipe, whose cost is
  /// per triangle. Open meshes (scans, the bundled targets) are always drawn from both sides.
  bool cull_closed_meshes = true;
  /// Skip whole runs of consecutive triangles before they reach the driver when a view cannot
  /// see them: runs entirely outside the view frustum, and runs whose every triangle faces away
  /// from the camera on meshes whose back faces are culled (above). On llvmpipe every triangle
  /// sent costs vertex shading and setup even when it is then clipped or culled. The triangles
  /// still drawn keep their order and the tests keep wide margins, so the image is bit for bit
  /// the one drawing everything gives; false draws everything (for comparison).
  bool skip_hidden_clusters = true;
  Eigen::Vector3f background_rgb = Eigen::Vector3f::Zero();  ///< [0, 1]
  DirectionalLight light;

  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

/// Near and far clip distances along z_C (metres). The depth buffer stores z_b ∝ 1/Z, with a
/// step of about 2⁻²⁴ near z_b = 1 (24-bit or 32-bit float buffers alike), so the depth step at
/// range Z is about Z² / (near · 2²⁴): 5 µm at 2 m for the default near = 0.05 m (measured
/// error ≤ 21 µm on a 45° plane at 1.3–3 m). `far` hardly matters; keep `near` as large as the
/// scene allows.
struct ClipRange {
  double near_m = 0.05;
  double far_m = 50.0;
};

/// The largest image a render may have: at most 16384 pixels a side and 2^26 (8192 × 8192) in
/// all (about 1.3 GB of buffers on the way), so that a typo cannot exhaust the memory.
inline constexpr int kMaxRenderSide_px = 16384;
inline constexpr long long kMaxRenderPixels = 1LL << 26;

/// The checks of a view, shared by Renderer::render and CameraRigParams::validate: valid
/// intrinsics (PinholeIntrinsics::validate) of at most kMaxRenderSide_px a side and
/// kMaxRenderPixels in all, and a clip range with 1e-6 m <= near < far <= 1e6 m (the bounds
/// keep the projection, which the GL pipeline holds in float, finite and non-degenerate).
/// Throws std::invalid_argument naming the field, prefixed by `who`.
void validate_view(const geometry::PinholeIntrinsics& intrinsics, const ClipRange& clip, const char* who = "Renderer");

/// What render() reads back; the right image of a stereo pair needs no depth.
enum class RenderOutputs { colour_and_depth, colour_only };

/// A rendered view, both images W × H with rows top first (v down).
struct RenderedView {
  io::RgbImage colour;
  /// Z along the optical axis z_C (metres), not the range along the ray; 0 where only
  /// background is seen (or beyond `far`). Empty for RenderOutputs::colour_only.
  io::DepthImage depth;
};

class Renderer {
 public:
  virtual ~Renderer() = default;
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Adds a mesh (copied into the backend: vertex buffers and a mipmapped texture are made
  /// once, here) at pose X_WT of its frame T in the world. Missing normals are computed
  /// (area-weighted, smooth); a mesh with a texture and uvs is drawn with the texture (uv v up,
  /// as OBJ), otherwise in its diffuse_rgb. Throws std::invalid_argument for an invalid mesh
  /// (no vertices or triangles, an index out of range, a position that is not finite or beyond
  /// ±1e6 m, attributes of the wrong count, a texture of the wrong size, a colour outside [0, 1])
  /// or a pose that is not a finite rigid motion within ±1e6 m.
  MeshId add_mesh(const io::TriangleMesh& mesh, const geometry::Posed& X_WT = geometry::Posed::Identity());

  /// Moves mesh `id` to X_WT. Throws std::invalid_argument for an unknown id or a pose whose
  /// rotation is not orthonormal or whose position is not finite or beyond ±1e6 m
  /// (geometry::kMaxCoordinate_m).
  void set_pose(MeshId id, const geometry::Posed& X_WT);
  void set_visible(MeshId id, bool visible);
  void set_background(const Eigen::Vector3f& rgb);
  void set_light(const DirectionalLight& light);

  /// Renders the scene seen by camera C at X_WC. Throws std::invalid_argument for what
  /// validate_view() rejects or a bad pose (as set_pose).
  [[nodiscard]] RenderedView render(const geometry::PinholeIntrinsics& intrinsics, const geometry::Posed& X_WC,
                                    const ClipRange& clip = {},
                                    RenderOutputs outputs = RenderOutputs::colour_and_depth);

  [[nodiscard]] int mesh_count() const { return mesh_count_; }
  /// The backend and driver, e.g. "OSMesa: llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5".
  [[nodiscard]] virtual std::string description() const = 0;

 protected:
  Renderer() = default;

  // The hooks receive validated arguments; ids are in [0, mesh_count()).
  virtual void do_add_mesh(const io::TriangleMesh& mesh, const geometry::Posed& X_WT) = 0;
  virtual void do_set_pose(int id, const geometry::Posed& X_WT) = 0;
  virtual void do_set_visible(int id, bool visible) = 0;
  virtual void do_set_background(const Eigen::Vector3f& rgb) = 0;
  virtual void do_set_light(const DirectionalLight& light) = 0;
  virtual RenderedView do_render(const geometry::PinholeIntrinsics& intrinsics, const geometry::Posed& X_WC,
                                 const ClipRange& clip, RenderOutputs outputs) = 0;

 private:
  int mesh_count_ = 0;
};

}  // namespace vbic::render
