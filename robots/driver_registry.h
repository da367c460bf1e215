#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/registry.h"
#include "robots/robot.h"
#include "robots/robot_config.h"

namespace gnm {

// One robot driver (`driver.type` in a robot file): the settings it reads and how to make it.
struct DriverEntry {
  std::string summary;            // one line: what it drives and how
  std::vector<std::string> keys;  // its settings besides type, watchdog_timeout, frame_grace
  bool can_stall = true;          // frames may stop arriving (hardware): frame_grace applies
  // The robot, not yet started. InputError or ConfigError for a bad setting.
  std::function<std::unique_ptr<Robot>(const RobotConfig&)> make;
  // Reads the settings without connecting to anything; empty where there is nothing to check
  // without a world (the simulator) or without the driver (ros in a build without ROS).
  std::function<void(const RobotConfig&)> validate;
};

using DriverRegistry = Registry<DriverEntry>;

// Every driver this build has, in the order listed to users.
const DriverRegistry& driverRegistry();

// Each driver registers itself from its own file.
void registerSimDriver(DriverRegistry& registry);      // robots/sim/sim_driver_entry.cpp
void registerProcessDriver(DriverRegistry& registry);  // robots/drivers/process_robot.cpp
void registerTelloDriver(DriverRegistry& registry);    // robots/drivers/tello_robot.cpp
void registerRosDriver(DriverRegistry& registry);      // robots/drivers/ros_robot.cpp, or
                                                       // ros_unavailable.cpp without roscpp

// A driver's validate step for drivers whose constructor only reads settings (start() is what
// connects): make it and drop it.
void validateByConstructing(const DriverEntry& entry, const RobotConfig& config);

}  // namespace gnm
