#include "vbic/autonomy/state_source.hpp"

#include <stdexcept>
#include <string>

namespace vbic::autonomy {

const char* to_string(StateSource source) {
  switch (source) {
    case StateSource::motion_capture: return "mocap";
    case StateSource::visual: return "visual";
  }
  return "?";
}

StateSource parse_state_source(std::string_view name) {
  for (const StateSource s : {StateSource::motion_capture, StateSource::visual}) {
    if (name == to_string(s)) return s;
  }
  throw std::invalid_argument("unknown state source '" + std::string(name) + "' (expected mocap or visual)");
}

}  // namespace vbic::autonomy
