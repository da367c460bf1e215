#pragma once

#include <mutex>

#include "robots/robot.h"

namespace gnm {

// The cmd_vel-mux rule every driver keeps: a command holds for `timeout` seconds; after that the
// held command is zero until the next one arrives. Thread-safe: the robot loop commands, the
// driver's own thread asks what to send.
class CommandWatchdog {
 public:
  explicit CommandWatchdog(double timeout) : timeout_(timeout) {}

  void command(const VelocityCommand& cmd, double now);
  void stop();
  // The command to hold at `now`. `expired_now` is set true exactly once per expiry, when a
  // non-zero command has just timed out, so the driver can send its stop and say so.
  VelocityCommand held(double now, bool* expired_now = nullptr);
  double timeout() const { return timeout_; }

 private:
  static bool isZero(const VelocityCommand& c) { return c.v == 0 && c.vy == 0 && c.w == 0; }

  const double timeout_;
  std::mutex mutex_;
  VelocityCommand held_;
  double last_command_ = 0.0;
  bool expired_ = false;
};

}  // namespace gnm
