#pragma once

#include <memory>

#include "robots/controllers/waypoint_controller.h"
#include "robots/robot_config.h"

namespace gnm {

// The controller a robot's `controller:` section names: authors | pure_pursuit | holonomic,
// tracking controller.waypoint_index. InputError (naming the robot file and key) for an unknown
// type, or a holonomic tracker on a base that cannot move sideways.
std::unique_ptr<WaypointController> makeWaypointController(const RobotConfig& robot);

}  // namespace gnm
