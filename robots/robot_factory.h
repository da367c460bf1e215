#pragma once

#include <memory>

#include "robots/robot.h"
#include "robots/robot_config.h"

namespace gnm {

namespace sim {
struct SimOptions;
}

// Makes the robot a config describes. With simulator options (a world, a start, ...) the robot
// is simulated whatever its driver says, so any robot file drives in the simulator; without,
// the config's driver (robots/driver_registry.h) makes it: `process` (a bridge program),
// `tello`, or `ros` (when gnm was built with roscpp; an InputError saying so otherwise). The
// result is started by the caller (Robot::start()); destroying it stops the robot.
std::unique_ptr<Robot> makeRobot(const RobotConfig& config, const sim::SimOptions* sim);

// Reads the driver section the way the driver will (every setting, its range, a camera that
// names a missing file) without connecting to anything: `gnm robots show` says what `robots
// check` would. ConfigError for a bad setting; a driver this build lacks (ros) is not an error.
void validateDriver(const RobotConfig& config);

}  // namespace gnm
