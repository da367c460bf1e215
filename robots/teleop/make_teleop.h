#pragma once

#include <functional>
#include <memory>
#include <string>

#include "core/registry.h"
#include "robots/robot.h"
#include "robots/teleop.h"

namespace gnm {

// One teleop source (`--teleop NAME[:ARGUMENT]`).
struct TeleopEntry {
  std::string usage;  // as the user writes it: "joystick[:DEVICE]", "path:FILE"
  enum class Argument { kNone, kOptional, kRequired } argument = Argument::kNone;
  // The source driving `robot`; `argument` is empty where none was given.
  std::function<std::unique_ptr<TeleopSource>(const std::string& argument, Robot& robot)> make;
};

using TeleopRegistry = Registry<TeleopEntry>;

// Every teleop source, in the order listed to users.
const TeleopRegistry& teleopRegistry();

// Each source registers itself from its own file:
void registerKeyboardTeleop(TeleopRegistry& registry);  // the terminal, with a live preview
void registerJoystickTeleop(TeleopRegistry& registry);  // a Linux joystick (deadman button)
void registerPathTeleop(TeleopRegistry& registry);      // a scripted path (teleop_path.h)

// "keyboard | joystick[:DEVICE] | path:FILE"
std::string teleopUsage();

// Makes a teleop source from its command-line spelling:
//   keyboard              the terminal (a live preview; needs a terminal on stdin)
//   joystick[:DEVICE]     a Linux joystick, default /dev/input/js0, deadman button 4
//   path:FILE             a scripted path (robots/teleop/teleop_path.h): waypoints followed by
//                         pure pursuit on the simulator's true pose (on hardware, on odometry),
//                         or timed segments
// InputError for anything else, naming what is expected.
std::unique_ptr<TeleopSource> makeTeleop(const std::string& spec, Robot& robot);

}  // namespace gnm
