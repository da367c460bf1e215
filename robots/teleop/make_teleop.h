#pragma once

#include <memory>
#include <string>

#include "robots/robot.h"
#include "robots/teleop.h"

namespace gnm {

// Makes a teleop source from its command-line spelling:
//   keyboard              the terminal (a live preview; needs a terminal on stdin)
//   joystick[:DEVICE]     a Linux joystick, default /dev/input/js0, deadman button 4
//   path:FILE             a scripted path (robots/teleop/teleop_path.h): waypoints followed by
//                         pure pursuit on the simulator's true pose (on hardware, on odometry),
//                         or timed segments
// InputError for anything else, naming what is expected.
std::unique_ptr<TeleopSource> makeTeleop(const std::string& spec, Robot& robot);

}  // namespace gnm
