// GlScene's meshes: welded, oriented and shaded vertices, their buffers and textures on the GPU.
#include "gl_functions.hpp"

#include "vbic/io/mesh_orientation.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace vbic::render::detail {
namespace {

// Area-weighted smooth normals, for meshes that came without any.
std::vector<Eigen::Vector3f> vertex_normals(const io::TriangleMesh& mesh) {
  std::vector<Eigen::Vector3f> n(mesh.positions.size(), Eigen::Vector3f::Zero());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3f& a = mesh.positions[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3f face = (mesh.positions[static_cast<std::size_t>(t[1])] - a)
                                     .cross(mesh.positions[static_cast<std::size_t>(t[2])] - a);
    for (int k = 0; k < 3; ++k) n[static_cast<std::size_t>(t[k])] += face;
  }
  for (Eigen::Vector3f& v : n) v = v.norm() > 0.0f ? v.normalized() : Eigen::Vector3f::UnitZ();
  return n;
}

}  // namespace

void GlScene::release(const GpuMesh& m) {
  gl_->DeleteBuffers(1, &m.vertex_buffer);
  gl_->DeleteBuffers(1, &m.index_buffer);
  if (m.texture != 0) gl_->DeleteTextures(1, &m.texture);
}

void GlScene::add_mesh(const io::TriangleMesh& given, const geometry::Posed& X_WT) {
  // Two-sided shading picks the side by the winding (gl_FrontFacing): a mesh wound against its
  // normals would be lit from behind, and an inside-out closed one culled where it is seen. Such
  // a mesh is drawn oriented (load_mesh orients files already; this is for meshes made in code).
  io::TriangleMesh oriented;
  const io::MeshOrientation orientation = io::analyse_orientation(given);
  if (orientation.orientable() && orientation.changes()) {
    oriented = given;
    (void)io::orient_consistently(oriented);
  }
  const io::TriangleMesh& mesh = oriented.triangles.empty() ? given : oriented;
  const std::vector<Eigen::Vector3f> computed = mesh.normals.empty() ? vertex_normals(mesh) : std::vector<Eigen::Vector3f>{};
  const std::vector<Eigen::Vector3f>& normals = mesh.normals.empty() ? computed : mesh.normals;
  const bool textured = !mesh.texture.empty() && !mesh.uvs.empty();
  std::vector<float> vertices(mesh.positions.size() * kFloatsPerVertex);
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    float* v = vertices.data() + i * kFloatsPerVertex;
    std::copy_n(mesh.positions[i].data(), 3, v);
    std::copy_n(normals[i].data(), 3, v + 3);
    // Texture rows are stored top first and uploaded as they are, so GL's t = 0 is the image's
    // top row; uv v is up (OBJ), hence t = 1 − v.
    v[6] = textured ? mesh.uvs[i].x() : 0.0f;
    v[7] = textured ? 1.0f - mesh.uvs[i].y() : 0.0f;
  }
  GpuMesh gpu;
  gpu.index_count = static_cast<GLsizei>(3 * mesh.triangles.size());
  gpu.diffuse_rgb = mesh.diffuse_rgb;
  gpu.closed = !cull_all_ && cull_closed_ && is_closed_surface(mesh);
  gpu.box_min_T = gpu.box_max_T = mesh.positions.front();
  for (const Eigen::Vector3f& p : mesh.positions) {
    gpu.box_min_T = gpu.box_min_T.cwiseMin(p);
    gpu.box_max_T = gpu.box_max_T.cwiseMax(p);
  }
  gpu.X_WT = X_WT;
  for (const Eigen::Vector3f& p : mesh.positions) gpu.extent_m = std::max(gpu.extent_m, double(p.cwiseAbs().maxCoeff()));
  if (skip_clusters_) gpu.clusters = make_triangle_clusters(mesh);
  gl_->GenBuffers(1, &gpu.vertex_buffer);
  gl_->GenBuffers(1, &gpu.index_buffer);
  try {
    upload(mesh, vertices, textured, gpu);
  } catch (...) {
    release(gpu);  // the mesh is not added: ids stay in step with the Renderer's count
    throw;
  }
  meshes_.push_back(gpu);
}

void GlScene::upload(const io::TriangleMesh& mesh, const std::vector<float>& vertices, bool textured, GpuMesh& gpu) {
  gl_->BindBuffer(GL_ARRAY_BUFFER, gpu.vertex_buffer);
  gl_->BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(float)), vertices.data(),
                  GL_STATIC_DRAW);
  static_assert(sizeof(Eigen::Vector3i) == 3 * sizeof(GLuint), "triangles must be packed GLuint triples");
  gl_->BindBuffer(GL_ELEMENT_ARRAY_BUFFER, gpu.index_buffer);
  gl_->BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.triangles.size() * sizeof(Eigen::Vector3i)),
                  mesh.triangles.data(), GL_STATIC_DRAW);
  gl_->BindBuffer(GL_ARRAY_BUFFER, 0);
  gl_->BindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
  throw_on_gl_error("uploading the mesh's vertex buffers");
  if (textured) upload_texture(mesh.texture, gpu);
}

void GlScene::upload_texture(const io::RgbImage& texture, GpuMesh& gpu) {
  GLint max_size = 0;
  gl_->GetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  if (texture.width > max_size || texture.height > max_size) {
    throw std::runtime_error("OpenGL: texture of " + std::to_string(texture.width) + " x " +
                             std::to_string(texture.height) + " exceeds GL_MAX_TEXTURE_SIZE " + std::to_string(max_size));
  }
  gl_->GenTextures(1, &gpu.texture);
  gpu.texture_width = texture.width;
  gpu.texture_height = texture.height;
  gl_->BindTexture(GL_TEXTURE_2D, gpu.texture);
  gl_->TexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, texture.width, texture.height, 0, GL_RGB, GL_UNSIGNED_BYTE,
               texture.rgb.data());
  if (mipmaps_) gl_->GenerateMipmap(GL_TEXTURE_2D);
  gl_->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, mipmaps_ ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR);
  gl_->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl_->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
  gl_->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
  gl_->BindTexture(GL_TEXTURE_2D, 0);
  throw_on_gl_error("uploading the mesh's texture");
}

}  // namespace vbic::render::detail
