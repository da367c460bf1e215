#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/clock.h"
#include "core/frame.h"
#include "robots/robot_config.h"

namespace gnm {

// A velocity command in the robot's body frame: v forward (m/s), vy left (m/s, holonomic bases
// only; others ignore it) and w counter-clockwise (rad/s).
struct VelocityCommand {
  double v = 0.0;
  double vy = 0.0;
  double w = 0.0;
  static VelocityCommand zero() { return {}; }
};

// Something that happened on the robot that a consumer must react to.
struct RobotEvent {
  enum class Kind { kCollision, kFault, kInfo };
  Kind kind = Kind::kInfo;
  double stamp = 0.0;
  std::string message;
};

// The robot can no longer run: its bridge died, it stopped answering, its camera is gone. The
// driver has already stopped (or landed) it when this is thrown; the message says why.
class RobotFault : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The one way to a robot, simulated or real: camera frames, velocity commands, odometry, stop.
// A consumer (recorder, navigator) cannot tell the simulator from hardware through it.
class Robot {
 public:
  virtual ~Robot() = default;

  virtual const RobotConfig& config() const = 0;
  // Connects, powers up, takes off: whatever the robot needs before frames and commands flow.
  virtual void start() = 0;
  // The next camera frame, at the config's frame_rate; nullopt when none arrives within
  // timeout_s (seconds of the robot's clock). A simulator advances its time here. Throws
  // RobotFault once the robot cannot go on (the fault is also among pollEvents()).
  virtual std::optional<Frame> nextFrame(double timeout_s) = 0;
  // Sets the velocity to hold until the next command; drivers clamp it to the config's limits.
  virtual void command(const VelocityCommand& cmd) = 0;
  // The latest odometry estimate (never ground truth).
  virtual Pose2 odometry() = 0;
  // Zero velocity now; safe to call at any time and more than once. Drivers also stop on exit.
  virtual void stop() = 0;
  // Events since the last call (collisions, faults), oldest first.
  virtual std::vector<RobotEvent> pollEvents() = 0;
  // The robot's clock: wall time for hardware, simulated time for the simulator.
  virtual Clock& clock() = 0;
};

}  // namespace gnm
