#include "target_texture.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

namespace vbic::tools {
namespace {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  int integer(int lo, int hi) { return lo + static_cast<int>(engine_() % static_cast<std::uint64_t>(hi - lo + 1)); }
  std::uint64_t bits() { return engine_(); }

 private:
  std::mt19937_64 engine_;
};

std::uint64_t mix(std::uint64_t x) {  // splitmix64 finaliser: a good lattice hash
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// Value noise on a lattice of `cells_x` × `cells_y` cells over the image, optionally periodic in x.
class ValueNoise {
 public:
  ValueNoise(std::uint64_t seed, int cells_x, int cells_y, bool wrap_x)
      : seed_(seed), cx_(std::max(1, cells_x)), cy_(std::max(1, cells_y)), wrap_(wrap_x) {}
  /// s, t in [0, 1] across the image; returns a value in [-1, 1].
  double at(double s, double t) const {
    const double x = s * cx_, y = t * cy_;
    const int i = static_cast<int>(std::floor(x)), j = static_cast<int>(std::floor(y));
    const double fx = smooth(x - i), fy = smooth(y - j);
    const double a = lattice(i, j), b = lattice(i + 1, j), c = lattice(i, j + 1), d = lattice(i + 1, j + 1);
    return (a + (b - a) * fx) * (1 - fy) + (c + (d - c) * fx) * fy;
  }

 private:
  static double smooth(double f) { return f * f * f * (f * (6 * f - 15) + 10); }
  double lattice(int i, int j) const {
    if (wrap_) i = ((i % cx_) + cx_) % cx_;
    const std::uint64_t h = mix(seed_ ^ mix(static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(j)));
    return static_cast<double>(h >> 11) * 0x1.0p-52 - 1.0;
  }
  std::uint64_t seed_;
  int cx_, cy_;
  bool wrap_;
};

struct Canvas {  // linear RGB in [0, 1], drawn into, then quantised
  int w, h;
  bool wrap_u;
  std::vector<std::array<float, 3>> px;
  void blend(int u, int v, const std::array<float, 3>& c, double alpha) {
    if (wrap_u) u = ((u % w) + w) % w;
    if (u < 0 || u >= w || v < 0 || v >= h || alpha <= 0) return;
    auto& p = px[static_cast<std::size_t>(v) * w + u];
    for (int k = 0; k < 3; ++k) p[k] = static_cast<float>(p[k] + (c[k] - p[k]) * std::min(1.0, alpha));
  }
};

std::array<float, 3> random_colour(Rng& rng) {
  return {static_cast<float>(rng.uniform(0, 1)), static_cast<float>(rng.uniform(0, 1)), static_cast<float>(rng.uniform(0, 1))};
}

void draw_blob(Canvas& c, Rng& rng) {
  const double cu = rng.uniform(0, c.w), cv = rng.uniform(0, c.h);
  const double ra = rng.uniform(4, 60), rb = ra * rng.uniform(0.3, 1.0), angle = rng.uniform(0, 3.14159);
  const auto colour = random_colour(rng);
  const double opacity = rng.uniform(0.5, 1.0), ca = std::cos(angle), sa = std::sin(angle);
  for (int v = static_cast<int>(cv - ra) - 1; v <= static_cast<int>(cv + ra) + 1; ++v) {
    for (int u = static_cast<int>(cu - ra) - 1; u <= static_cast<int>(cu + ra) + 1; ++u) {
      const double du = u - cu, dv = v - cv;
      const double x = (ca * du + sa * dv) / ra, y = (-sa * du + ca * dv) / rb;
      const double edge_px = (1 - std::sqrt(x * x + y * y)) * rb;  // ~distance inside the rim
      c.blend(u, v, colour, opacity * std::clamp(edge_px + 0.5, 0.0, 1.0));
    }
  }
}

void draw_line(Canvas& c, Rng& rng) {
  const double u0 = rng.uniform(0, c.w), v0 = rng.uniform(0, c.h);
  const double length = rng.uniform(20, 300), angle = rng.uniform(0, 6.28318), half_width = rng.uniform(0.5, 2.5);
  const float grey = rng.uniform(0, 1) < 0.5 ? 0.05f : 0.95f;
  const double du = std::cos(angle), dv = std::sin(angle);
  for (double s = 0; s <= length; s += 0.5) {
    for (double o = -half_width - 1; o <= half_width + 1; o += 0.5) {
      const double u = u0 + s * du - o * dv, v = v0 + s * dv + o * du;
      c.blend(static_cast<int>(std::lround(u)), static_cast<int>(std::lround(v)), {grey, grey, grey},
              std::clamp(half_width + 0.5 - std::abs(o), 0.0, 1.0));
    }
  }
}

void draw_mark(Canvas& c, Rng& rng) {
  const int u0 = rng.integer(0, c.w - 1), v0 = rng.integer(0, c.h - 1), s = rng.integer(2, 6);
  const float ink = rng.uniform(0, 1) < 0.5 ? 0.0f : 1.0f, paper = 1.0f - ink;
  const int kind = rng.integer(0, 2);
  for (int dv = -s; dv < s; ++dv) {
    for (int du = -s; du < s; ++du) {
      bool on = false;
      if (kind == 0) on = std::abs(du) < s / 2 + 1 && std::abs(dv) < s / 2 + 1;  // square on a frame
      if (kind == 1) on = du == 0 || dv == 0 || du == -1 || dv == -1;           // cross
      if (kind == 2) on = (du < 0) != (dv < 0);                                  // 2x2 checker
      const float g = on ? ink : paper;
      c.blend(u0 + du, v0 + dv, {g, g, g}, 1.0);
    }
  }
}

io::RgbImage quantise(const Canvas& c) {
  io::RgbImage image;
  image.width = c.w;
  image.height = c.h;
  image.rgb.reserve(c.px.size() * 3);
  for (const auto& p : c.px) {
    for (float x : p) image.rgb.push_back(static_cast<std::uint8_t>(std::lround(255 * std::clamp(x, 0.0f, 1.0f))));
  }
  return image;
}

}  // namespace

io::RgbImage make_feature_texture(const TextureOptions& o) {
  Rng rng(o.seed);
  Canvas c{o.width, o.height, o.wrap_u, std::vector<std::array<float, 3>>(static_cast<std::size_t>(o.width) * o.height)};
  // Octaves from 512 px to 4 px; the fine ones keep a large share so that every scale has texture.
  std::vector<ValueNoise> octaves, chroma;
  std::vector<double> weights;
  for (double wavelength = 512; wavelength >= 4; wavelength /= 2) {
    octaves.emplace_back(rng.bits(), static_cast<int>(std::lround(o.width / wavelength)),
                         static_cast<int>(std::lround(o.height / wavelength)), o.wrap_u);
    weights.push_back(std::pow(wavelength / 512.0, 0.3));
  }
  for (int k = 0; k < 2; ++k) chroma.emplace_back(rng.bits(), std::max(1, o.width / 256), std::max(1, o.height / 256), o.wrap_u);
  const std::array<float, 3> warm = {0.85f, 0.55f, 0.30f}, cool = {0.30f, 0.55f, 0.80f};
  double weight_sum = 0;
  for (double w : weights) weight_sum += w;
  for (int v = 0; v < o.height; ++v) {
    for (int u = 0; u < o.width; ++u) {
      const double s = (u + 0.5) / o.width, t = (v + 0.5) / o.height;
      double luminance = 0;
      for (std::size_t k = 0; k < octaves.size(); ++k) luminance += weights[k] * octaves[k].at(s, t);
      luminance = std::clamp(0.5 + 1.1 * luminance / weight_sum, 0.0, 1.0);
      const double hue = 0.5 + 0.5 * chroma[0].at(s, t), saturation = 0.6 + 0.4 * chroma[1].at(s, t);
      auto& p = c.px[static_cast<std::size_t>(v) * o.width + u];
      for (int k = 0; k < 3; ++k) {
        const double tint = warm[k] + (cool[k] - warm[k]) * hue;
        p[k] = static_cast<float>(luminance * (1 - saturation + saturation * 2 * tint));
      }
    }
  }
  const double area_mpx = o.width * static_cast<double>(o.height) * 1e-6;  // counts scale with the area
  for (int i = 0; i < static_cast<int>(250 * area_mpx); ++i) draw_blob(c, rng);
  for (int i = 0; i < static_cast<int>(120 * area_mpx); ++i) draw_line(c, rng);
  for (int i = 0; i < static_cast<int>(1500 * area_mpx); ++i) draw_mark(c, rng);
  return quantise(c);
}

io::RgbImage make_featureless_texture(const TextureOptions& o) {
  Rng rng(o.seed);
  const ValueNoise wash(rng.bits(), std::max(1, o.width / 512), std::max(1, o.height / 512), o.wrap_u);
  const double angle = rng.uniform(0, 6.28318);
  Canvas c{o.width, o.height, o.wrap_u, std::vector<std::array<float, 3>>(static_cast<std::size_t>(o.width) * o.height)};
  for (int v = 0; v < o.height; ++v) {
    for (int u = 0; u < o.width; ++u) {
      const double s = (u + 0.5) / o.width, t = (v + 0.5) / o.height;
      const double g = 0.70 + 0.04 * ((s - 0.5) * std::cos(angle) + (t - 0.5) * std::sin(angle)) * 2 + 0.01 * wash.at(s, t);
      c.px[static_cast<std::size_t>(v) * o.width + u] = {static_cast<float>(g), static_cast<float>(g * 0.98),
                                                         static_cast<float>(g * 0.95)};
    }
  }
  return quantise(c);
}

}  // namespace vbic::tools
