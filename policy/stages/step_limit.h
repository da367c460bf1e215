#pragma once

#include "robots/robot.h"

namespace gnm {

struct StepLimitOptions {
  double max_step = 0.25;       // m per control period (0: no cap)
  double cautious_start = 0.5;  // m (0: no cautious start)
};

// Stage "limit" of the navigator: at most max_step metres per control period. The loop sees one
// frame a period; a robot that moves farther than that between frames outruns its own
// localisation (a Jackal at 2 m/s and 4 Hz moves 0.5 m a frame). Half that while cautious: a
// run starts where the robot was put, which the map has not confirmed, so until the first
// sideways fix against a map image (for at most cautious_start metres), and on the final
// approach. The speed is scaled, the curvature kept.
class StepLimit {
 public:
  using Options = StepLimitOptions;
  explicit StepLimit(Options options = {}) : options_(options) {}

  bool cautious(bool approaching, bool fixed_this_run, double driven_this_run) const {
    return approaching || (!fixed_this_run && driven_this_run < options_.cautious_start);
  }
  VelocityCommand limit(VelocityCommand command, double frame_rate, bool cautious) const;
  const Options& options() const { return options_; }

 private:
  Options options_;
};

}  // namespace gnm
