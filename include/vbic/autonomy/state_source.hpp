#pragma once
/// \file
/// Where the controller's state comes from: motion capture, or the IMU corrected by the camera
/// poses of the feature mapper (visual_inertial_estimator.hpp). Its names, as scenario files and
/// mission.yaml spell them, are parsed here and nowhere else.

#include <string_view>

namespace vbic::autonomy {

enum class StateSource : unsigned char { motion_capture, visual };

/// "mocap" or "visual".
[[nodiscard]] const char* to_string(StateSource source);

/// The state source named `name`; throws std::invalid_argument naming the value and the choices.
[[nodiscard]] StateSource parse_state_source(std::string_view name);

}  // namespace vbic::autonomy
