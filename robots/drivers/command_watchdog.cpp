#include "robots/drivers/command_watchdog.h"

namespace gnm {

void CommandWatchdog::command(const VelocityCommand& cmd, double now) {
  std::lock_guard lock(mutex_);
  held_ = cmd;
  last_command_ = now;
  expired_ = false;
}

void CommandWatchdog::stop() {
  std::lock_guard lock(mutex_);
  held_ = VelocityCommand::zero();
}

VelocityCommand CommandWatchdog::held(double now, bool* expired_now) {
  std::lock_guard lock(mutex_);
  if (expired_now) *expired_now = false;
  if (now - last_command_ > timeout_ && !isZero(held_)) {
    held_ = VelocityCommand::zero();
    if (!expired_ && expired_now) *expired_now = true;
    expired_ = true;
  }
  return held_;
}

}  // namespace gnm
