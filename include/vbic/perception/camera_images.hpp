#pragma once
/// \file
/// The images of one camera frame, as a camera delivers them to the mapping (and a plant to the
/// runtime): `colour` is the left image of a stereo pair (then `right` is set) or the colour
/// image of an RGB-D camera (then `depth` is set, pixel-aligned with it).
#include "vbic/io/image.hpp"

namespace vbic::perception {

struct CameraImages {
  io::RgbImage colour;
  io::RgbImage right;
  io::DepthImage depth;
  double timestamp_s = 0.0;
};

}  // namespace vbic::perception
