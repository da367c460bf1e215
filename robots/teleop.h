#pragma once

#include <optional>

#include "core/frame.h"
#include "robots/robot.h"

namespace gnm {

// A source of velocity commands standing in for (or being) a human operator: the keyboard, a
// joystick, or a scripted path. Called once per frame with the newest frame.
class TeleopSource {
 public:
  virtual ~TeleopSource() = default;
  // The command to send now; nullopt when the operator is done (quit, or the path has ended).
  virtual std::optional<VelocityCommand> next(const Frame& latest) = 0;
};

}  // namespace gnm
