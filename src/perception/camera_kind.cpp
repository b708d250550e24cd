#include "vbic/perception/camera_kind.hpp"

#include <stdexcept>
#include <string>

namespace vbic::perception {

std::string_view to_string(CameraKind kind) {
  switch (kind) {
    case CameraKind::stereo: return "stereo";
    case CameraKind::rgbd: return "rgbd";
  }
  return "?";
}

CameraKind parse_camera_kind(std::string_view name) {
  for (const CameraKind k : kCameraKinds) {
    if (name == to_string(k)) return k;
  }
  throw std::invalid_argument("unknown camera kind '" + std::string(name) + "' (expected stereo or rgbd)");
}

}  // namespace vbic::perception
