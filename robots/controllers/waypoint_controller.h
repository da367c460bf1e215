#pragma once

#include <string>
#include <vector>

#include "robots/robot.h"
#include "robots/robot_config.h"

namespace gnm {

// One waypoint as a navigation model predicts it: robot frame at the time of the observation
// (x forward, y left) in normalised units (one unit = one control period at top speed, so
// metres = units * max_v / frame_rate) and the predicted heading there as (cos, sin). The k-th
// waypoint (0-based) is k + 1 control periods ahead.
struct NormalisedWaypoint {
  double x = 0, y = 0, cos_yaw = 1, sin_yaw = 0;
};

// Turns a model's normalised waypoints into a velocity command for one robot (like a Nav2
// controller plugin: one method, the robot's config as its limits). Implementations never
// return a command outside the config's limits (see clampCommand()).
class WaypointController {
 public:
  virtual ~WaypointController() = default;
  // `waypoints`: the model's prediction, cumulative, nearest first. An empty list or a waypoint
  // index past its end is an std::invalid_argument.
  virtual VelocityCommand compute(const std::vector<NormalisedWaypoint>& waypoints,
                                  const RobotConfig& robot) const = 0;
  virtual std::string name() const = 0;
};

}  // namespace gnm
