#pragma once

#include <string>
#include <vector>

#include "robots/controllers/waypoint_controller.h"

namespace gnm {

// waypoints[index], or std::invalid_argument naming both sizes when there is no such waypoint.
const NormalisedWaypoint& selectWaypoint(const std::vector<NormalisedWaypoint>& waypoints,
                                         int index);

}  // namespace gnm
