// Meshes in through assimp (any format it reads), out as OBJ + MTL + PNG written by hand: the
// OBJ writer is a few lines and keeps the output byte-for-byte deterministic.
#include "cloud_readers.hpp"
#include "image_codec.hpp"
#include "vbic/io/atomic_file.hpp"
#include "vbic/io/mesh_orientation.hpp"
#include "vbic/io/triangle_mesh.hpp"

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>

namespace vbic::io {
namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw std::runtime_error("mesh '" + path.string() + "': " + what);
}

struct Merger {
  const aiScene* scene = nullptr;
  TriangleMesh mesh;
  bool all_have_uvs = true;
  const aiMaterial* first_material = nullptr;  // of the first sub-mesh, for the colour
  const aiMaterial* textured_material = nullptr;
  aiString texture_name;

  // Appends every sub-mesh under `node`, in the root's frame (the mesh's own frame).
  void add_node(const aiNode* node, const aiMatrix4x4& X_parent) {
    const aiMatrix4x4 X = X_parent * node->mTransformation;
    for (unsigned k = 0; k < node->mNumMeshes; ++k) add_mesh(scene->mMeshes[node->mMeshes[k]], X);
    for (unsigned c = 0; c < node->mNumChildren; ++c) add_node(node->mChildren[c], X);
  }

  void add_mesh(const aiMesh* m, const aiMatrix4x4& X) {
    const aiMaterial* material = m->mMaterialIndex < scene->mNumMaterials ? scene->mMaterials[m->mMaterialIndex] : nullptr;
    if (!first_material) first_material = material;
    if (material && !textured_material) {
      for (aiTextureType type : {aiTextureType_DIFFUSE, aiTextureType_BASE_COLOR}) {
        if (material->GetTextureCount(type) > 0 && material->GetTexture(type, 0, &texture_name) == AI_SUCCESS) {
          textured_material = material;
          break;
        }
      }
    }
    // Normals transform with the inverse transpose; a mirroring transform flips the winding.
    const aiMatrix3x3 N = aiMatrix3x3(X).Inverse().Transpose();
    const bool mirrored = aiMatrix3x3(X).Determinant() < 0;
    const int base = static_cast<int>(mesh.positions.size());
    all_have_uvs = all_have_uvs && m->HasTextureCoords(0);
    for (unsigned i = 0; i < m->mNumVertices; ++i) {
      const aiVector3D p = X * m->mVertices[i];
      mesh.positions.emplace_back(p.x, p.y, p.z);
      if (m->HasNormals()) {
        aiVector3D n = N * m->mNormals[i];
        const float length = n.Length();
        // assimp leaves NaN on vertices of zero-area faces; zero marks "no normal" instead.
        if (std::isfinite(length) && length > 0) n /= length; else n = aiVector3D(0, 0, 0);
        mesh.normals.emplace_back(n.x, n.y, n.z);
      } else {
        mesh.normals.emplace_back(0.f, 0.f, 0.f);  // cannot happen after aiProcess_GenSmoothNormals
      }
      const aiVector3D uv = m->HasTextureCoords(0) ? m->mTextureCoords[0][i] : aiVector3D(0, 0, 0);
      mesh.uvs.emplace_back(uv.x, uv.y);
    }
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      const aiFace& face = m->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines are not surfaces
      Eigen::Vector3i t(base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[1]),
                        base + static_cast<int>(face.mIndices[2]));
      if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) continue;
      if (mirrored) std::swap(t[1], t[2]);
      mesh.triangles.push_back(t);
    }
  }
};

RgbImage load_texture(const std::filesystem::path& mesh_path, const aiScene* scene, const aiString& name) {
  // glTF/GLB and FBX carry their images inside the file ("*0" or the original file name).
  if (const aiTexture* embedded = scene->GetEmbeddedTexture(name.C_Str())) {
    const std::string what = mesh_path.string() + "' embedded texture '" + name.C_Str();
    if (embedded->mHeight == 0) {  // compressed (PNG, JPEG) bytes
      const auto* bytes = reinterpret_cast<const std::uint8_t*>(embedded->pcData);
      return detail::decode_rgb(std::vector<std::uint8_t>(bytes, bytes + embedded->mWidth), what);
    }
    RgbImage image;  // raw BGRA texels
    image.width = static_cast<int>(embedded->mWidth);
    image.height = static_cast<int>(embedded->mHeight);
    for (unsigned i = 0; i < embedded->mWidth * embedded->mHeight; ++i) {
      const aiTexel& t = embedded->pcData[i];
      image.rgb.insert(image.rgb.end(), {t.r, t.g, t.b});
    }
    return image;
  }
  std::string relative = name.C_Str();
  std::replace(relative.begin(), relative.end(), '\\', '/');  // OBJ files written on Windows
  const std::filesystem::path file = mesh_path.parent_path() / relative;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) fail(mesh_path, "texture '" + file.string() + "' not found");
  return detail::decode_rgb(detail::read_file_bytes(file), file.string());
}

void append(std::string& s, float x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);  // shortest text that reads back exactly
  s.append(buf, r.ptr);
}

}  // namespace

namespace {

// assimp's PLY reader (5.2.5) loops forever on a header that stops before 'end_header', aborts
// (ai_assert) on a face of fewer than 3 indices, and trusts the header's counts: a PLY file (by
// extension or by its magic, which assimp also sniffs) is checked by our own reader first.
void check_ply(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open for reading");
  char magic[5] = {};
  in.read(magic, 4);
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const bool sniffed = std::string_view(magic, 3) == "ply" && (magic[3] == '\n' || magic[3] == '\r');
  if (ext != ".ply" && !sniffed) return;
  try {
    const std::vector<std::uint8_t> bytes = detail::read_file_bytes(path);
    detail::validate_ply_mesh(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  } catch (const std::runtime_error& e) {
    fail(path, e.what());
  }
}

}  // namespace

TriangleMesh load_mesh(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "no such file");
  check_ply(path);
  Assimp::Importer importer;
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const unsigned flags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_GenSmoothNormals |
                         aiProcess_SortByPType | aiProcess_ValidateDataStructure;
  const aiScene* scene = importer.ReadFile(path.string(), flags);
  if (!scene || !scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
    fail(path, std::string("cannot load: ") + importer.GetErrorString());
  }
  Merger merger;
  merger.scene = scene;
  merger.add_node(scene->mRootNode, aiMatrix4x4());
  if (merger.mesh.triangles.empty()) fail(path, "no triangles");
  // Per-vertex uvs only make sense when every part has them.
  if (!merger.all_have_uvs) merger.mesh.uvs.clear();
  TriangleMesh mesh = std::move(merger.mesh);
  if (const aiMaterial* material = merger.textured_material ? merger.textured_material : merger.first_material) {
    aiColor3D kd(0.8f, 0.8f, 0.8f);
    if (material->Get(AI_MATKEY_COLOR_DIFFUSE, kd) == AI_SUCCESS) {
      mesh.diffuse_rgb = Eigen::Vector3f(kd.r, kd.g, kd.b).cwiseMax(0.f).cwiseMin(1.f);
    }
  }
  if (merger.textured_material) mesh.texture = load_texture(path, scene, merger.texture_name);
  try {
    mesh.validate();
    // Exported and scanned meshes often wind their faces away from their normals, or come inside
    // out; contact and culling need them counter-clockwise seen from outside.
    const MeshOrientation orientation = orient_consistently(mesh);
    if (orientation.changes()) {
      std::clog << "note: mesh '" << path.string() << "': " << orientation.summary(mesh.triangles.size()) << '\n';
    }
  } catch (const std::invalid_argument& e) {
    fail(path, e.what());
  }
  return mesh;
}

void save_mesh_obj(const std::filesystem::path& obj_path, const TriangleMesh& mesh) {
  mesh.validate();
  const std::string stem = obj_path.stem().string();
  const std::filesystem::path dir = obj_path.parent_path();
  const bool textured = !mesh.texture.empty();
  // The OBJ goes last, so that when it appears the files it names are already there.
  if (textured) write_rgb_png(dir / (stem + ".png"), mesh.texture);
  std::string mtl = "# vbic\nnewmtl vbic_material\nKa 0 0 0\nKd ";
  for (int k = 0; k < 3; ++k) {
    append(mtl, mesh.diffuse_rgb[k]);
    mtl += k < 2 ? ' ' : '\n';
  }
  mtl += "Ks 0 0 0\nillum 1\n";
  if (textured) mtl += "map_Kd " + stem + ".png\n";
  write_file_atomically(dir / (stem + ".mtl"), [&](std::ostream& out) { out << mtl; });

  std::string obj;
  obj.reserve(mesh.positions.size() * 80 + mesh.triangles.size() * 40);
  obj += "# vbic triangle mesh, metres\nmtllib " + stem + ".mtl\nusemtl vbic_material\n";
  auto add_vector = [&](const char* tag, const auto& v) {
    obj += tag;
    for (int k = 0; k < v.size(); ++k) {
      obj += ' ';
      append(obj, v[k]);
    }
    obj += '\n';
  };
  for (const auto& p : mesh.positions) add_vector("v", p);
  for (const auto& uv : mesh.uvs) add_vector("vt", uv);
  for (const auto& n : mesh.normals) add_vector("vn", n);
  const bool has_uv = !mesh.uvs.empty();
  const bool has_n = !mesh.normals.empty();
  for (const auto& t : mesh.triangles) {
    obj += 'f';
    for (int k = 0; k < 3; ++k) {
      const std::string i = std::to_string(t[k] + 1);  // OBJ indices start at 1
      obj += ' ' + i;
      if (has_uv || has_n) obj += '/' + (has_uv ? i : std::string());
      if (has_n) obj += '/' + i;
    }
    obj += '\n';
  }
  write_file_atomically(obj_path, [&](std::ostream& out) { out << obj; });
}

}  // namespace vbic::io
