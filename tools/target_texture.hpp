#pragma once
// Procedural textures for the bundled targets (make_targets). Deterministic for a given seed on
// every platform: the generator draws from std::mt19937_64 through its own uniform mapping,
// never through the implementation-defined std:: distributions.

#include "vbic/io/image.hpp"

#include <cstdint>

namespace vbic::tools {

struct TextureOptions {
  int width = 1024;    ///< pixels
  int height = 1024;   ///< pixels
  std::uint64_t seed = 1;
  bool wrap_u = false;  ///< periodic across the left/right edges (a closed pipe)
};

/// Rich in features at every scale, for ORB / FAST: multi-octave value noise (wavelengths 512 px
/// down to 4 px) in two colours, plus random soft blobs, line segments, and small black/white marks
/// (squares, crosses, 2x2 checkers) that make strong corners at the finest scale.
io::RgbImage make_feature_texture(const TextureOptions& options);

/// Nearly uniform: a light grey with a ±4 % linear gradient and a very low-frequency wash (no
/// feature below ~500 px); FAST finds (almost) no corners in it.
io::RgbImage make_featureless_texture(const TextureOptions& options);

}  // namespace vbic::tools
