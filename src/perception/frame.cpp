// validate(Frame): what the mapper indexes and casts without checking, checked where a frame enters.
#include "vbic/perception/frame.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace vbic::perception {

void validate(const Frame& frame) {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("Frame: " + what); };
  if (!std::isfinite(frame.timestamp_s)) fail("timestamp_s must be finite");
  for (std::size_t l = 0; l < frame.level_scale.size(); ++l) {
    if (!(std::isfinite(frame.level_scale[l]) && frame.level_scale[l] > 0)) {
      fail("level_scale[" + std::to_string(l) + "] must be finite and > 0");
    }
  }
  for (std::size_t i = 0; i < frame.features.size(); ++i) {
    const Feature& f = frame.features[i];
    const std::string at = "feature " + std::to_string(i) + ": ";
    if (!f.uv.allFinite() || f.uv.cwiseAbs().maxCoeff() > kMaxFeatureCoordinate_px) {
      fail(at + "uv must be finite, within ±1e6 px");
    }
    // The octave indexes level_scale (when given): outside it is a read out of bounds.
    const int levels = frame.level_scale.empty() ? 1 << 30 : static_cast<int>(frame.level_scale.size());
    if (f.octave < 0 || f.octave >= levels) {
      fail(at + "octave " + std::to_string(f.octave) + " is not one of the " + std::to_string(frame.level_scale.size()) +
           " pyramid levels of level_scale");
    }
    if (!(std::isfinite(f.depth_m) && f.depth_m >= 0)) fail(at + "depth_m must be finite and >= 0");
    if (!std::isfinite(f.u_right) || (f.has_stereo() && std::abs(f.u_right) > kMaxFeatureCoordinate_px)) {
      fail(at + "u_right must be finite (within ±1e6 px where the feature has depth)");
    }
  }
}

}  // namespace vbic::perception
