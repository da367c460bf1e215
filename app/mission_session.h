#pragma once

#include <memory>
#include <optional>
#include <string>

#include "policy/mission.h"
#include "policy/navigator_setup.h"
#include "robots/robot.h"
#include "robots/robot_config.h"
#include "robots/sim/sim_options.h"

namespace gnm::app {

// The mission's objects, loaded and checked completely before anything moves. Problems with the
// files the mission names are reported at the mission's line for that key.
struct LoadedMission {
  Mission mission;
  RobotConfig robot;
  std::unique_ptr<NavigatorSetup> setup;
  // Simulated: the robot, already put down where the mission starts, and that pose.
  std::unique_ptr<Robot> sim_robot;
  sim::SimOptions sim;
  std::optional<NodeId> start_node;  // where the robot starts in the map, when known
};

// Loads a mission file and everything it names (robot, map, model, world), checks its steps
// against the map, and in the simulator puts the robot down where the mission starts, before
// anything moves. ConfigError at the mission's line for the key whose file is at fault.
LoadedMission loadMission(const std::string& path, bool realtime = false);

}  // namespace gnm::app
