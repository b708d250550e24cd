#pragma once
/// \file
/// The kinds of camera the mapping takes: a rectified stereo pair, or colour with registered
/// depth (RGB-D). Their names, as scenario files and command lines spell them, are parsed here
/// and nowhere else.

#include <array>
#include <string_view>

namespace vbic::perception {

enum class CameraKind { stereo, rgbd };

inline constexpr std::array<CameraKind, 2> kCameraKinds = {CameraKind::stereo, CameraKind::rgbd};

/// "stereo" or "rgbd".
[[nodiscard]] std::string_view to_string(CameraKind kind);

/// The kind named `name`; throws std::invalid_argument naming the value and the choices.
[[nodiscard]] CameraKind parse_camera_kind(std::string_view name);

}  // namespace vbic::perception
