#include "policy/stages/step_limit.h"

#include <cmath>

namespace gnm {

VelocityCommand StepLimit::limit(VelocityCommand command, double frame_rate, bool cautious) const {
  const double max_step = cautious ? 0.5 * options_.max_step : options_.max_step;
  double scale = 1.0;
  const double speed = std::hypot(command.v, command.vy);
  if (max_step > 0 && speed > max_step * frame_rate) scale = max_step * frame_rate / speed;
  const double turn = std::abs(command.w);
  if (options_.max_turn_step > 0 && turn > options_.max_turn_step * frame_rate)
    scale = std::min(scale, options_.max_turn_step * frame_rate / turn);
  command.v *= scale;
  command.vy *= scale;
  command.w *= scale;
  return command;
}

}  // namespace gnm
