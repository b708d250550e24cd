// Argument checks shared by every backend: the hooks only ever see valid input.
#include "vbic/render/renderer.hpp"

#include "vbic/geometry/point_cloud.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace vbic::render {
namespace {

[[noreturn]] void fail(const std::string& message) { throw std::invalid_argument("Renderer: " + message); }

void check_colour(const Eigen::Vector3f& rgb, const char* what) {
  for (int i = 0; i < 3; ++i) {
    if (!(rgb[i] >= 0.0f && rgb[i] <= 1.0f)) {
      fail(std::string(what) + " must be in [0, 1], got component " + std::to_string(i) + " = " +
           std::to_string(rgb[i]));
    }
  }
}

void check_light(const DirectionalLight& light) {
  // A norm that overflows (1e300) would normalise the direction to zero: an unlit scene.
  if (!(light.direction_W.allFinite() && light.direction_W.norm() > 0.0 && std::isfinite(light.direction_W.norm()))) {
    fail("light direction_W must be finite and non-zero, with a finite norm");
  }
  check_colour(light.diffuse_rgb, "light diffuse_rgb");
  check_colour(light.ambient_rgb, "light ambient_rgb");
}

void check_pose(const geometry::Posed& X, const char* what) {
  const Eigen::Matrix3d R = X.linear();
  const double orthogonality_error = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (!X.matrix().allFinite() || orthogonality_error > 1e-6 || R.determinant() < 0.0) {
    fail(std::string(what) + " must be a finite rigid transform (rotation error " +
         std::to_string(orthogonality_error) + ")");
  }
  // The GL pipeline holds the modelview in float: far beyond the coordinate bound it is garbage.
  if (X.translation().cwiseAbs().maxCoeff() > geometry::kMaxCoordinate_m) {
    fail(std::string(what) + " is beyond ±1e6 m (geometry::kMaxCoordinate_m)");
  }
}

// The renderer's own needs; io::TriangleMesh::validate() is the full check at file load.
void check_mesh(const io::TriangleMesh& mesh) {
  const auto n = static_cast<int>(mesh.positions.size());
  if (n == 0 || mesh.triangles.empty()) fail("mesh has no vertices or no triangles");
  if (!mesh.normals.empty() && mesh.normals.size() != mesh.positions.size()) {
    fail("mesh has " + std::to_string(mesh.normals.size()) + " normals for " + std::to_string(n) + " positions");
  }
  if (!mesh.uvs.empty() && mesh.uvs.size() != mesh.positions.size()) {
    fail("mesh has " + std::to_string(mesh.uvs.size()) + " uvs for " + std::to_string(n) + " positions");
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3i& tri = mesh.triangles[t];
    if (tri.minCoeff() < 0 || tri.maxCoeff() >= n) {
      fail("mesh triangle " + std::to_string(t) + " indexes a vertex outside [0, " + std::to_string(n) + ")");
    }
  }
  for (const Eigen::Vector3f& p : mesh.positions) {
    if (!p.allFinite()) fail("mesh has a non-finite position");
    if (p.cwiseAbs().maxCoeff() > geometry::kMaxCoordinate_m) fail("mesh has a position beyond ±1e6 m");
  }
  const io::RgbImage& tex = mesh.texture;
  if (!tex.empty() && (tex.width < 0 || tex.height < 0 ||
                       tex.rgb.size() != 3 * static_cast<std::size_t>(tex.width) * tex.height)) {
    fail("mesh texture holds " + std::to_string(tex.rgb.size()) + " bytes for " + std::to_string(tex.width) + " x " +
         std::to_string(tex.height) + " RGB pixels");
  }
  check_colour(mesh.diffuse_rgb, "mesh diffuse_rgb");
}

}  // namespace

void validate_view(const geometry::PinholeIntrinsics& intrinsics, const ClipRange& clip, const char* who) {
  intrinsics.validate();
  const std::string prefix = std::string(who) + ": ";
  if (intrinsics.width > kMaxRenderSide_px || intrinsics.height > kMaxRenderSide_px ||
      static_cast<long long>(intrinsics.width) * intrinsics.height > kMaxRenderPixels) {
    throw std::invalid_argument(prefix + "an image of " + std::to_string(intrinsics.width) + " x " +
                                std::to_string(intrinsics.height) + " pixels; expected at most " +
                                std::to_string(kMaxRenderSide_px) + " a side and " + std::to_string(kMaxRenderPixels) +
                                " pixels in all");
  }
  if (!(std::isfinite(clip.near_m) && std::isfinite(clip.far_m) && clip.near_m >= 1e-6 && clip.far_m > clip.near_m &&
        clip.far_m <= geometry::kMaxCoordinate_m)) {
    throw std::invalid_argument(prefix + "clip range needs 1e-6 m <= near < far <= 1e6 m, got near " +
                                std::to_string(clip.near_m) + " m, far " + std::to_string(clip.far_m) + " m");
  }
}

void RendererParams::validate() const {
  if (!(max_anisotropy >= 1.0f && std::isfinite(max_anisotropy))) {
    fail("max_anisotropy must be >= 1, got " + std::to_string(max_anisotropy));
  }
  check_colour(background_rgb, "background_rgb");
  check_light(light);
}

MeshId Renderer::add_mesh(const io::TriangleMesh& mesh, const geometry::Posed& X_WT) {
  check_mesh(mesh);
  check_pose(X_WT, "X_WT");
  do_add_mesh(mesh, X_WT);
  return MeshId{mesh_count_++};
}

void Renderer::set_pose(MeshId id, const geometry::Posed& X_WT) {
  if (id.value < 0 || id.value >= mesh_count_) fail("unknown mesh id " + std::to_string(id.value));
  check_pose(X_WT, "X_WT");
  do_set_pose(id.value, X_WT);
}

void Renderer::set_visible(MeshId id, bool visible) {
  if (id.value < 0 || id.value >= mesh_count_) fail("unknown mesh id " + std::to_string(id.value));
  do_set_visible(id.value, visible);
}

void Renderer::set_background(const Eigen::Vector3f& rgb) {
  check_colour(rgb, "background");
  do_set_background(rgb);
}

void Renderer::set_light(const DirectionalLight& light) {
  check_light(light);
  do_set_light(light);
}

RenderedView Renderer::render(const geometry::PinholeIntrinsics& intrinsics, const geometry::Posed& X_WC,
                              const ClipRange& clip, RenderOutputs outputs) {
  validate_view(intrinsics, clip);
  check_pose(X_WC, "X_WC");
  return do_render(intrinsics, X_WC, clip, outputs);
}

}  // namespace vbic::render
