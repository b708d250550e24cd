#include "vbic/planning/footpoint.hpp"

namespace vbic::planning {

std::string_view to_string(FootpointStatus status) {
  switch (status) {
    case FootpointStatus::ok: return "ok";
    case FootpointStatus::miss: return "miss";
    case FootpointStatus::hole: return "hole";
    case FootpointStatus::edge: return "edge";
    case FootpointStatus::grazing: return "grazing";
    case FootpointStatus::too_few_points: return "too_few_points";
    case FootpointStatus::no_convergence: return "no_convergence";
  }
  return "unknown";
}

}  // namespace vbic::planning
