#pragma once

#include <vector>

#include "robots/controllers/waypoint_controller.h"

namespace gnm {

// A controller's command, unless it leaves the robot where it is without turning toward the
// target (the last waypoint): then a turn in place toward it. The authors' conversion, for one,
// clips a target behind to no speed and a small turn the wrong way (atan(dy/dx) with dx < 0),
// and the robot would stand until the time limit. Robots that cannot turn in place (Ackermann)
// get the controller's command unchanged.
VelocityCommand turnInPlaceIfStalled(const VelocityCommand& command,
                                     const std::vector<NormalisedWaypoint>& waypoints,
                                     const RobotConfig& robot);

}  // namespace gnm
