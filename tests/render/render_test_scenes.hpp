#pragma once
// Meshes, textures and image measurements shared by the render tests (and the benchmark).

#include "vbic/geometry/pinhole_camera.hpp"
#include "vbic/io/image.hpp"
#include "vbic/io/triangle_mesh.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <utility>
#include <vector>

namespace vbic::render::testing {

// A square of side `side_m` in the x–y plane of its frame T, centred at T's origin, normal +z_T,
// uv (0, 0) at (−s/2, −s/2) and (1, 1) at (+s/2, +s/2): p_T = ((u − ½) s, (v − ½) s, 0).
inline io::TriangleMesh make_quad(double side_m, io::RgbImage texture = {}) {
  const auto h = static_cast<float>(0.5 * side_m);
  io::TriangleMesh mesh;
  mesh.positions = {{-h, -h, 0.0f}, {h, -h, 0.0f}, {h, h, 0.0f}, {-h, h, 0.0f}};
  mesh.normals.assign(4, Eigen::Vector3f::UnitZ());
  mesh.uvs = {{0.0f, 0.0f}, {1.0f, 0.0f}, {1.0f, 1.0f}, {0.0f, 1.0f}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  mesh.texture = std::move(texture);
  return mesh;
}

// A UV sphere of radius r in its frame T: 2 · slices · (stacks − 1) triangles wound
// counter-clockwise seen from outside (a closed surface), uv = (longitude, latitude), duplicated
// vertices along the seam.
inline io::TriangleMesh make_uv_sphere(double r, int slices, int stacks, io::RgbImage texture = {}) {
  io::TriangleMesh mesh;
  for (int j = 0; j <= stacks; ++j) {
    const double theta = std::numbers::pi * j / stacks;  // from the north pole
    for (int i = 0; i <= slices; ++i) {
      const double phi = 2.0 * std::numbers::pi * i / slices;
      const Eigen::Vector3d n(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
      mesh.positions.push_back((r * n).cast<float>());
      mesh.normals.push_back(n.cast<float>());
      mesh.uvs.emplace_back(static_cast<float>(i) / slices, 1.0f - static_cast<float>(j) / stacks);
    }
  }
  const int row = slices + 1;
  for (int j = 0; j < stacks; ++j) {
    for (int i = 0; i < slices; ++i) {
      const int a = j * row + i, b = a + 1, c = a + row, d = c + 1;
      if (j > 0) mesh.triangles.emplace_back(a, c, b);           // none at the north pole
      if (j < stacks - 1) mesh.triangles.emplace_back(b, c, d);  // none at the south pole
    }
  }
  mesh.texture = std::move(texture);
  return mesh;
}

// Point of the quad's texture coordinate (u, v) (v up) in T.
inline Eigen::Vector3d quad_point(double side_m, double u, double v) { return {(u - 0.5) * side_m, (v - 0.5) * side_m, 0.0}; }

// A uniform `grey` texture with dark square markers of `marker_texels` side centred on the given
// uv (v up, as the mesh's uvs).
inline io::RgbImage marker_texture(int size, const std::vector<Eigen::Vector2d>& centres_uv, int marker_texels,
                                   std::uint8_t grey = 200, std::uint8_t dark = 20) {
  io::RgbImage tex{size, size, std::vector<std::uint8_t>(3 * static_cast<std::size_t>(size) * size, grey)};
  for (const Eigen::Vector2d& c : centres_uv) {
    // Texel (i, j) (row j from the top) covers u ∈ [i, i+1]/size, v ∈ [size−j−1, size−j]/size.
    const double ci = c.x() * size, cj = (1.0 - c.y()) * size;
    for (int j = 0; j < size; ++j) {
      for (int i = 0; i < size; ++i) {
        if (std::abs(i + 0.5 - ci) < 0.5 * marker_texels && std::abs(j + 0.5 - cj) < 0.5 * marker_texels) {
          std::uint8_t* p = tex.pixel(i, j);
          p[0] = p[1] = p[2] = dark;
        }
      }
    }
  }
  return tex;
}

// A checkerboard of `cell` texels, black and white.
inline io::RgbImage checker_texture(int size, int cell) {
  io::RgbImage tex{size, size, std::vector<std::uint8_t>(3 * static_cast<std::size_t>(size) * size)};
  for (int j = 0; j < size; ++j) {
    for (int i = 0; i < size; ++i) {
      const std::uint8_t c = ((i / cell + j / cell) % 2) == 0 ? 255 : 0;
      std::uint8_t* p = tex.pixel(i, j);
      p[0] = p[1] = p[2] = c;
    }
  }
  return tex;
}

// Centroid of darkness (background − grey, clamped at 0) in a (2r+1)² window around a guess;
// nullopt when the window holds no dark pixel. Linear texture filtering is symmetric, so the
// darkness-weighted centroid of a square marker is its centre.
inline std::optional<Eigen::Vector2d> dark_centroid(const io::RgbImage& image, const Eigen::Vector2d& guess, int r,
                                                    double background_grey) {
  double w_sum = 0.0;
  Eigen::Vector2d acc = Eigen::Vector2d::Zero();
  const int u0 = static_cast<int>(std::lround(guess.x())), v0 = static_cast<int>(std::lround(guess.y()));
  for (int v = v0 - r; v <= v0 + r; ++v) {
    for (int u = u0 - r; u <= u0 + r; ++u) {
      if (u < 0 || v < 0 || u >= image.width || v >= image.height) continue;
      const double w = std::max(0.0, background_grey - image.pixel(u, v)[1]);
      w_sum += w;
      acc += w * Eigen::Vector2d(u, v);
    }
  }
  if (w_sum <= 0.0) return std::nullopt;
  return acc / w_sum;
}

inline geometry::PinholeIntrinsics vga_intrinsics() {
  geometry::PinholeIntrinsics k;
  k.fx = 525.0;
  k.fy = 520.0;
  k.cx = 319.2;  // deliberately off-centre and non-integer
  k.cy = 241.7;
  k.width = 640;
  k.height = 480;
  return k;
}

}  // namespace vbic::render::testing
