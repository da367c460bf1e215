#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/registry.h"
#include "robots/controllers/waypoint_controller.h"
#include "robots/robot_config.h"

namespace gnm {

// One waypoint controller (`controller.type` in a robot file).
struct ControllerEntry {
  std::string summary;            // one line: how it turns waypoints into a command
  std::vector<std::string> keys;  // its settings besides type and waypoint_index
  // The controller for this robot; InputError (naming the robot file and key) where the robot
  // cannot use it.
  std::function<std::unique_ptr<WaypointController>(const RobotConfig&)> make;
};

using ControllerRegistry = Registry<ControllerEntry>;

// Every controller, in the order listed to users.
const ControllerRegistry& controllerRegistry();

// Each controller registers itself from its own file.
void registerAuthorsController(ControllerRegistry& registry);      // authors_controller.cpp
void registerPurePursuitController(ControllerRegistry& registry);  // pure_pursuit_controller.cpp
void registerHolonomicController(ControllerRegistry& registry);    // holonomic_controller.cpp

// The controller a robot's `controller:` section names, tracking controller.waypoint_index.
// InputError (naming the robot file and key) for an unknown type, or a controller the robot
// cannot use (a holonomic tracker on a base that cannot move sideways).
std::unique_ptr<WaypointController> makeWaypointController(const RobotConfig& robot);

// "robots/jackal.yaml: controller.": the prefix of a controller setting in messages.
std::string controllerKeyPrefix(const RobotConfig& robot);

}  // namespace gnm
