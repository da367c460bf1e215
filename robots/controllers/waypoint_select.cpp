#include "robots/controllers/waypoint_select.h"

#include <stdexcept>

namespace gnm {

const NormalisedWaypoint& selectWaypoint(const std::vector<NormalisedWaypoint>& waypoints,
                                         int index) {
  if (index < 0 || static_cast<std::size_t>(index) >= waypoints.size())
    throw std::invalid_argument("controller: waypoint_index " + std::to_string(index) +
                                " but the model predicted " + std::to_string(waypoints.size()) +
                                " waypoints");
  return waypoints[index];
}

}  // namespace gnm
