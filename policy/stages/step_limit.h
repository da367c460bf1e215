#pragma once

#include "robots/robot.h"

namespace gnm {

struct StepLimitOptions {
  double max_step = 0.25;       // m per control period (0: no cap)
  double cautious_start = 0.5;  // m (0: no cautious start)
  // rad per control period at most (0: no cap): a robot that turns farther than this between
  // frames shares little of one view with the next, and the fixes and the model's context that
  // compare them lose it (a Jackal at 4 rad/s and 4 Hz turns 57 degrees a frame).
  double max_turn_step = 0.35;
};

// Stage "limit" of the navigator: at most max_step metres and max_turn_step radians per control
// period. The loop sees one
// frame a period; a robot that moves farther than that between frames outruns its own
// localisation (a Jackal at 2 m/s and 4 Hz moves 0.5 m a frame). Half that while cautious: a
// run starts where the robot was put, which the map has not confirmed, so until the first
// sideways fix against a map image (for at most cautious_start metres), and on the final
// approach. The speed and the turn rate are scaled together: the curvature is kept.
class StepLimit {
 public:
  using Options = StepLimitOptions;
  explicit StepLimit(Options options = {}) : options_(options) {}

  bool cautious(bool approaching, bool fixed_this_run, double driven_this_run) const {
    return approaching || (!fixed_this_run && driven_this_run < options_.cautious_start);
  }
  VelocityCommand limit(VelocityCommand command, double frame_rate, bool cautious) const;

 private:
  Options options_;
};

}  // namespace gnm
