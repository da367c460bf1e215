#include "policy/safety_monitor.h"

#include <stdexcept>

namespace gnm {

SafetyMonitor::SafetyMonitor(const RobotConfig& robot, const SafetyOptions& options)
    : robot_(robot), options_(options) {
  if (!(options_.late_frame_periods > 0) || !(options_.no_frames_give_up > 0))
    throw std::invalid_argument("SafetyOptions: frame limits must be > 0");
  if (options_.lost_steps < 1 || options_.recovery_steps < 0 || options_.model_failures_give_up < 1)
    throw std::invalid_argument("SafetyOptions: step counts must be >= 1");
}

double SafetyMonitor::frameTimeout() const {
  return options_.late_frame_periods / robot_.frame_rate;
}

void SafetyMonitor::frameArrived(double t) { last_frame_ = t; }

bool SafetyMonitor::framesGivenUp(double now) const {
  return now - last_frame_ > options_.no_frames_give_up;
}

bool SafetyMonitor::modelFailed() {
  ++model_failures_;
  return model_failures_ >= options_.model_failures_give_up;
}

SafetyMonitor::Mode SafetyMonitor::localised(bool lost) {
  if (!lost) {
    lost_ = 0;
    recovering_ = 0;
    mode_ = Mode::kDriving;
    return mode_;
  }
  ++lost_;
  if (mode_ == Mode::kRecovering) {
    if (++recovering_ > options_.recovery_steps) mode_ = Mode::kGiveUp;
  } else if (lost_ >= options_.lost_steps) {
    mode_ = options_.recovery_steps > 0 ? Mode::kRecovering : Mode::kGiveUp;
    recovering_ = 1;
  }
  return mode_;
}

VelocityCommand SafetyMonitor::recoveryCommand() const {
  VelocityCommand c;
  if (robot_.drive == DriveType::kAckermann) {
    c.v = -options_.recovery_fraction * robot_.max_v;
  } else {
    c.w = options_.recovery_fraction * robot_.max_w;
  }
  return c;
}

const char* SafetyMonitor::recoveryName(DriveType drive) {
  return drive == DriveType::kAckermann ? "backing up slowly" : "turning in place";
}

bool SafetyMonitor::timeUp(double now) const {
  return options_.time_limit > 0 && now - t0_ >= options_.time_limit;
}

}  // namespace gnm
