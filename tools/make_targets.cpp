// Writes the bundled textured targets, data/targets/<name>/<name>.obj (+ .mtl, .png).
// Usage: make_targets [--seed N] [--out DIR] [--only NAME]     (defaults: 7, data/targets, all)
// Each mesh samples an analytic surface exactly at its vertices (data/targets/README.md states
// the surfaces and frames); uvs follow arc length so the texture has ~kPixelsPerMetre everywhere.
#include "target_texture.hpp"
#include "vbic/io/triangle_mesh.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace {

using vbic::io::TriangleMesh;
using Eigen::Vector2d;
using Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;
constexpr double kPixelsPerMetre = 1024;

struct Vertex {
  Vector3d p;   // metres, target frame T
  Vector3d n;   // outward unit normal
  Vector2d st;  // texture coordinates in metres (arc length)
};

struct Target {
  std::string name;
  TriangleMesh mesh;
  Vector2d texture_size_m;  // the st extent mapped onto the whole texture
  bool featureless = false;
  bool wrap_u = false;
};

// Appends a vertex, rounded to what the OBJ is meant to carry (1 µm, 1e-4 normals, 1e-6 uvs;
// round numbers keep the text short) and a triangle fixer that orients faces outwards.
int add(TriangleMesh& m, const Vertex& v) {
  auto round_to = [](double x, double q) { return static_cast<float>(std::round(x / q) * q); };
  m.positions.emplace_back(round_to(v.p.x(), 1e-6), round_to(v.p.y(), 1e-6), round_to(v.p.z(), 1e-6));
  const Vector3d n = v.n.normalized();
  m.normals.emplace_back(round_to(n.x(), 1e-4), round_to(n.y(), 1e-4), round_to(n.z(), 1e-4));
  m.uvs.emplace_back(static_cast<float>(v.st.x()), static_cast<float>(v.st.y()));  // scaled in finish()
  return static_cast<int>(m.positions.size()) - 1;
}

// Counter-clockwise seen from outside: the face normal agrees with the outward vertex normals.
void add_triangle(TriangleMesh& m, int a, int b, int c) {
  const Eigen::Vector3f face = (m.positions[b] - m.positions[a]).cross(m.positions[c] - m.positions[a]);
  const Eigen::Vector3f outward = m.normals[a] + m.normals[b] + m.normals[c];
  if (face.dot(outward) >= 0) m.triangles.emplace_back(a, b, c);
  else m.triangles.emplace_back(a, c, b);
}

// A (na+1) x (nb+1) grid of samples of vertex(i, j), two triangles per cell.
void grid(TriangleMesh& m, int na, int nb, const std::function<Vertex(int, int)>& vertex) {
  const int base = static_cast<int>(m.positions.size());
  for (int j = 0; j <= nb; ++j) for (int i = 0; i <= na; ++i) add(m, vertex(i, j));
  auto id = [&](int i, int j) { return base + j * (na + 1) + i; };
  for (int j = 0; j < nb; ++j) {
    for (int i = 0; i < na; ++i) {
      add_triangle(m, id(i, j), id(i + 1, j), id(i + 1, j + 1));
      add_triangle(m, id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  }
}

Target make_board(const std::string& name, bool featureless) {  // z = 0, 1.0 m x 0.8 m
  Target t{name, {}, {1.0, 0.8}, featureless, false};
  grid(t.mesh, 110, 88, [](int i, int j) {
    const double x = -0.5 + i / 110.0, y = -0.4 + 0.8 * j / 88.0;
    return Vertex{{x, y, 0}, {0, 0, 1}, {x + 0.5, y + 0.4}};
  });
  return t;
}

Target make_half_cylinder() {  // x² + z² = 0.3², z ≥ 0, |y| ≤ 0.4; axis y
  const double r = 0.3, length = 0.8;
  Target t{"half_cylinder", {}, {kPi * r, length}, false, false};
  grid(t.mesh, 120, 84, [&](int i, int j) {
    const double phi = -kPi / 2 + kPi * i / 120.0, y = -length / 2 + length * j / 84.0;
    const Vector3d n(std::sin(phi), 0, std::cos(phi));
    return Vertex{r * n + Vector3d(0, y, 0), n, {(phi + kPi / 2) * r, y + length / 2}};
  });
  return t;
}

Target make_pipe() {  // x² + y² = 0.15², |z| ≤ 0.6; open ends; the u seam at +x
  const double r = 0.15, length = 1.2;
  Target t{"pipe", {}, {2 * kPi * r, length}, false, true};
  grid(t.mesh, 112, 100, [&](int i, int j) {
    const double phi = 2 * kPi * i / 112.0, z = -length / 2 + length * j / 100.0;
    const Vector3d n(std::cos(phi), std::sin(phi), 0);
    return Vertex{r * n + Vector3d(0, 0, z), n, {phi * r, z + length / 2}};
  });
  return t;
}

Target make_dome() {  // |p - (0, 0, -R cos θ_max)| = R, z ≥ 0: a spherical cap on the xy plane
  const double R = 0.5, theta_max = kPi / 3, rho_max = R * theta_max;
  const int rings = 58;
  Target t{"dome", {}, {2 * rho_max, 2 * rho_max}, false, false};
  // Azimuthal equidistant rings: ring i at geodesic distance rho_i from the apex, 6i vertices.
  auto vertex = [&](double rho, double phi) {
    const double theta = rho / R;
    const Vector3d n(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
    return Vertex{R * n - Vector3d(0, 0, R * std::cos(theta_max)), n,
                  {rho_max + rho * std::cos(phi), rho_max + rho * std::sin(phi)}};
  };
  std::vector<int> inner{add(t.mesh, vertex(0, 0))};
  for (int i = 1; i <= rings; ++i) {
    std::vector<int> outer;
    const int n = 6 * i, m = static_cast<int>(inner.size());
    for (int k = 0; k < n; ++k) outer.push_back(add(t.mesh, vertex(rho_max * i / rings, 2 * kPi * k / n)));
    // Zip the two rings together, advancing the one whose next vertex comes first in angle.
    for (int a = 0, b = 0; a < m || b < n;) {
      const bool advance_inner = m > 1 && a < m && (b == n || (a + 1.0) / m < (b + 1.0) / n);
      if (advance_inner) {
        add_triangle(t.mesh, inner[a], outer[b % n], inner[(a + 1) % m]);
        ++a;
      } else {
        add_triangle(t.mesh, inner[a % m], outer[b], outer[(b + 1) % n]);
        ++b;
        if (m == 1 && b == n) a = m;
      }
    }
    inner = outer;
  }
  return t;
}

// NACA 4-digit half-thickness (closed trailing edge) at chord fraction x, for thickness t/c.
double naca_half_thickness(double x, double thickness) {
  return 5 * thickness * (0.2969 * std::sqrt(x) - 0.1260 * x - 0.3516 * x * x + 0.2843 * x * x * x - 0.1036 * x * x * x * x);
}

// The blade surface at loop parameter sigma in [-π, π] (−π: trailing edge, lower side; 0: leading
// edge; π: trailing edge, upper side) and span z: NACA 0018, chord 0.6 → 0.4 m, twist 0 → −10°,
// about the quarter-chord line (the z axis).
Vector3d blade_point(double sigma, double z) {
  const double span = 1.2, chord = 0.6 - 0.2 * z / span, twist = -10.0 * kPi / 180 * z / span;
  const double x = (1 - std::cos(sigma)) / 2;
  const double y = (sigma < 0 ? -1 : 1) * naca_half_thickness(x, 0.18);
  const Eigen::Vector2d local((x - 0.25) * chord, y * chord);
  const Eigen::Vector2d turned = Eigen::Rotation2Dd(twist) * local;
  return {turned.x(), turned.y(), z};
}

Target make_blade() {
  const int around = 180, along = 72;
  const double span = 1.2;
  Target t{"blade", {}, {0, span}, false, false};
  std::vector<std::vector<Vertex>> rows(along + 1);
  for (int j = 0; j <= along; ++j) {
    const double z = span * j / along;
    double s = 0;  // arc length along this section, metres
    for (int i = 0; i <= around; ++i) {
      const double sigma = -kPi + 2 * kPi * i / around, h = 1e-6;
      const Vector3d p = blade_point(sigma, z);
      if (i > 0) s += (p - rows[j].back().p).norm();
      // Tangents by differences, one-sided at the trailing edge and the ends of the span.
      const double s0 = std::max(-kPi, sigma - h), s1 = std::min(kPi, sigma + h);
      const double z0 = std::max(0.0, z - h), z1 = std::min(span, z + h);
      Vector3d n = (blade_point(s1, z) - blade_point(s0, z)).cross(blade_point(sigma, z1) - blade_point(sigma, z0));
      const Vector3d mid = blade_point(kPi / 2, z);  // mid-chord on the section's axis side
      const Vector3d inside(0.5 * (mid.x() + blade_point(-kPi / 2, z).x()), 0.5 * (mid.y() + blade_point(-kPi / 2, z).y()), z);
      if (n.dot(p - inside) < 0) n = -n;
      rows[j].push_back({p, n.normalized(), {s, z}});
    }
    t.texture_size_m.x() = std::max(t.texture_size_m.x(), s);
  }
  grid(t.mesh, around, along, [&](int i, int j) { return rows[j][i]; });
  return t;
}

Target make_freeform() {  // z = h(x, y) on [-0.5, 0.5]²
  auto h = [](double x, double y) {
    return 0.12 * x * x + 0.08 * y * y + 0.025 * std::sin(2 * kPi * (0.8 * x + 0.3)) * std::cos(2 * kPi * 0.6 * y);
  };
  Target t{"freeform", {}, {1.0, 1.0}, false, false};
  grid(t.mesh, 104, 104, [&](int i, int j) {
    const double x = -0.5 + i / 104.0, y = -0.5 + j / 104.0, d = 1e-6;
    const double hx = (h(x + d, y) - h(x - d, y)) / (2 * d), hy = (h(x, y + d) - h(x, y - d)) / (2 * d);
    return Vertex{{x, y, h(x, y)}, Vector3d(-hx, -hy, 1).normalized(), {x + 0.5, y + 0.5}};
  });
  return t;
}

void finish_and_save(Target& t, std::uint64_t seed, const std::filesystem::path& out_dir) {
  vbic::tools::TextureOptions o;
  o.width = static_cast<int>(std::lround(t.texture_size_m.x() * kPixelsPerMetre));
  o.height = static_cast<int>(std::lround(t.texture_size_m.y() * kPixelsPerMetre));
  o.seed = seed;
  o.wrap_u = t.wrap_u;
  t.mesh.texture = t.featureless ? vbic::tools::make_featureless_texture(o) : vbic::tools::make_feature_texture(o);
  for (auto& uv : t.mesh.uvs) {
    uv = Eigen::Vector2f(static_cast<float>(std::round(uv.x() / t.texture_size_m.x() * 1e6) * 1e-6),
                         static_cast<float>(std::round(uv.y() / t.texture_size_m.y() * 1e6) * 1e-6));
  }
  t.mesh.diffuse_rgb = Eigen::Vector3f::Ones();  // the texture carries the colour
  const std::filesystem::path dir = out_dir / t.name;
  std::filesystem::create_directories(dir);
  vbic::io::save_mesh_obj(dir / (t.name + ".obj"), t.mesh);
  std::printf("%-18s %6zu vertices %6zu triangles, texture %d x %d (%.0f px/m)\n", t.name.c_str(), t.mesh.positions.size(),
              t.mesh.triangles.size(), o.width, o.height, kPixelsPerMetre);
}

}  // namespace

int main(int argc, char** argv) {
  std::uint64_t seed = 7;
  std::filesystem::path out = "data/targets";
  std::string only;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 < argc && arg == "--seed") seed = std::strtoull(argv[++i], nullptr, 10);
    else if (i + 1 < argc && arg == "--out") out = argv[++i];
    else if (i + 1 < argc && arg == "--only") only = argv[++i];
    else {
      std::fprintf(stderr, "usage: %s [--seed N] [--out DIR] [--only NAME]\n", argv[0]);
      return 2;
    }
  }
  try {
    const std::vector<std::function<Target()>> makers = {
        [] { return make_board("board", false); }, [] { return make_board("board_featureless", true); }, make_half_cylinder, make_pipe, make_dome,
        make_blade, make_freeform};
    for (std::size_t k = 0; k < makers.size(); ++k) {
      Target t = makers[k]();
      if (!only.empty() && t.name != only) continue;
      finish_and_save(t, seed * 1000 + k, out);  // each target its own texture, all from one seed
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
