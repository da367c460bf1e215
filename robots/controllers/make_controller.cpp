#include "robots/controllers/make_controller.h"

#include "core/errors.h"
#include "robots/controllers/authors_controller.h"
#include "robots/controllers/holonomic_controller.h"
#include "robots/controllers/pure_pursuit_controller.h"

namespace gnm {

std::unique_ptr<WaypointController> makeWaypointController(const RobotConfig& robot) {
  const ControllerConfig& c = robot.controller;
  const std::string where = (robot.file.empty() ? robot.name : robot.file) + ": controller.";
  if (c.waypoint_index < 0)
    throw InputError(where + "waypoint_index: expected a number >= 0, got " +
                     std::to_string(c.waypoint_index));
  if (c.type == "authors") return std::make_unique<AuthorsController>(c.waypoint_index);
  if (c.type == "pure_pursuit")
    return std::make_unique<PurePursuitController>(c.waypoint_index, c.lookahead);
  if (c.type == "holonomic") {
    if (robot.drive != DriveType::kHolonomic)
      throw InputError(where + "type: 'holonomic' needs drive: holonomic, this robot is " +
                       toString(robot.drive) + " (use authors or pure_pursuit)");
    return std::make_unique<HolonomicController>(c.waypoint_index, c.gain);
  }
  throw InputError(where + "type: expected authors, pure_pursuit or holonomic, got '" + c.type +
                   "'");
}

}  // namespace gnm
