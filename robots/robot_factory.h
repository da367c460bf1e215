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
// the config's driver decides. Only the sim driver exists so far: the other driver types
// (process, tello, ros) arrive with the hardware issue, and asking for one is an InputError.
// The result is started by the caller (Robot::start()).
std::unique_ptr<Robot> makeRobot(const RobotConfig& config, const sim::SimOptions* sim);

}  // namespace gnm
