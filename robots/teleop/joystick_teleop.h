#pragma once

#include <optional>
#include <string>
#include <vector>

#include "robots/robot_config.h"
#include "robots/teleop.h"

namespace gnm {

// Drives from a Linux joystick (/dev/input/js*, the joystick API of linux/joystick.h). The
// robot moves only while the deadman button is held: forward speed from one stick axis (up is
// forward), turn rate from another (left is counter-clockwise), with a dead zone, scaled to
// max_v and max_w. The quit button (if any) ends the teleop; so does unplugging the device.
class JoystickTeleop : public TeleopSource {
 public:
  struct Options {
    std::string device = "/dev/input/js0";
    int axis_v = 1;          // left stick, vertical (negative up)
    int axis_w = 0;          // left stick, horizontal (negative left)
    int axis_vy = -1;        // holonomic sideways speed axis (-1: none)
    int deadman_button = 4;  // left shoulder on most pads
    int quit_button = -1;    // -1: none
    double deadzone = 0.1;   // fraction of full deflection ignored around the centre
  };

  // Throws InputError naming the device when it cannot be opened.
  JoystickTeleop(const RobotConfig& robot, Options options);
  ~JoystickTeleop() override;
  JoystickTeleop(const JoystickTeleop&) = delete;
  JoystickTeleop& operator=(const JoystickTeleop&) = delete;

  std::optional<VelocityCommand> next(const Frame& latest) override;
  bool deadmanHeld() const;

 private:
  void drain();
  double axis(int index) const;

  RobotConfig robot_;
  Options o_;
  int fd_ = -1;
  bool gone_ = false;
  std::vector<int> axes_;
  std::vector<bool> buttons_;
};

}  // namespace gnm
