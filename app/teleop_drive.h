#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "robots/robot.h"
#include "robots/teleop.h"

namespace gnm::app {

// What a teleoperated drive does around the loop it shares with every other: recording a
// traversal, driving the simulator by hand, teaching a benchmark's map.
struct TeleopDriveHooks {
  // Asked before waiting for each frame: a reason to end now (Ctrl-C), or nothing.
  std::function<std::optional<std::string>()> before_frame;
  // The events the robot reported since the last frame (collisions, faults, notes).
  std::function<void(const std::vector<RobotEvent>&)> on_events;
  // Each frame before the teleop answers it: a reason to end there (a duration reached).
  std::function<std::optional<std::string>(const Frame&)> on_frame;
  // Each frame once the teleop's command for it went to the robot.
  std::function<void(const Frame&)> after_command;
  // Seconds of robot time without a frame before the drive fails (std::runtime_error); 0 waits
  // for as long as it takes.
  double no_frame_limit = 5.0;
};

// The teleop's answer to each frame goes to the robot until the teleop ends ("the teleop
// ended") or a hook gives a reason, which is returned. The robot is not stopped here: the caller
// stops it first, on every exit, and then finishes its files.
std::string driveByTeleop(Robot& robot, TeleopSource& teleop, const TeleopDriveHooks& hooks);

}  // namespace gnm::app
