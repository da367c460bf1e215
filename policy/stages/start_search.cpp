#include "policy/stages/start_search.h"

#include <cmath>
#include <numbers>

namespace gnm {

void StartSearch::begin(double yaw) {
  active_ = true;
  last_yaw_ = yaw;
  turned_ = 0;
  steps_ = 0;
}

std::optional<VelocityCommand> StartSearch::turn(double yaw, const RobotConfig& robot) {
  if (!active_) return std::nullopt;
  turned_ += std::abs(std::remainder(yaw - last_yaw_, 2 * std::numbers::pi));
  last_yaw_ = yaw;
  const double rate = options_.turn_share * robot.max_w;
  const double expected_steps = rate > 0 ? options_.max_turn / rate * robot.frame_rate : 0;
  if (turned_ >= options_.max_turn || ++steps_ > options_.step_allowance * expected_steps) {
    active_ = false;
    return std::nullopt;
  }
  VelocityCommand c;
  c.w = rate;
  return c;
}

}  // namespace gnm
