#include "policy/stages/step_limit.h"

#include <cmath>

namespace gnm {

VelocityCommand StepLimit::limit(VelocityCommand command, double frame_rate, bool cautious) const {
  const double max_step = cautious ? 0.5 * options_.max_step : options_.max_step;
  if (max_step <= 0) return command;
  const double speed = std::hypot(command.v, command.vy);
  const double cap = max_step * frame_rate;
  if (speed <= cap) return command;
  const double scale = cap / speed;
  command.v *= scale;
  command.vy *= scale;
  command.w *= scale;
  return command;
}

}  // namespace gnm
