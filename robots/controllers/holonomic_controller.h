#pragma once

#include "robots/controllers/waypoint_controller.h"

namespace gnm {

// A holonomic tracker (quadrotor, omnidirectional base): planar velocity straight at the
// un-normalised waypoint, covering it in the time the model meant ((index + 1) control
// periods) times `gain`, and a yaw rate turning toward the waypoint's predicted heading over the
// same time; |(v, vy)| is scaled onto max_v when longer, w clipped to max_w.
class HolonomicController : public WaypointController {
 public:
  HolonomicController(int waypoint_index, double gain) : index_(waypoint_index), gain_(gain) {}
  VelocityCommand compute(const std::vector<NormalisedWaypoint>& waypoints,
                          const RobotConfig& robot) const override;
  std::string name() const override { return "holonomic"; }

 private:
  int index_;
  double gain_;
};

}  // namespace gnm
