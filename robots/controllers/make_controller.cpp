#include "robots/controllers/make_controller.h"

#include "core/errors.h"

namespace gnm {

const ControllerRegistry& controllerRegistry() {
  static const ControllerRegistry registry = [] {
    ControllerRegistry r("controller");
    registerAuthorsController(r);
    registerPurePursuitController(r);
    registerHolonomicController(r);
    return r;
  }();
  return registry;
}

std::string controllerKeyPrefix(const RobotConfig& robot) {
  return (robot.file.empty() ? robot.name : robot.file) + ": controller.";
}

std::unique_ptr<WaypointController> makeWaypointController(const RobotConfig& robot) {
  const ControllerConfig& c = robot.controller;
  const std::string where = controllerKeyPrefix(robot);
  if (c.waypoint_index < 0)
    throw InputError(where + "waypoint_index: expected a number >= 0, got " +
                     std::to_string(c.waypoint_index));
  const ControllerRegistry& controllers = controllerRegistry();
  if (const ControllerEntry* entry = controllers.find(c.type)) return entry->make(robot);
  throw InputError(where + "type: expected " + controllers.listed() + ", got '" + c.type + "'");
}

}  // namespace gnm
