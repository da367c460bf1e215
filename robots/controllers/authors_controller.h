#pragma once

#include "robots/controllers/waypoint_controller.h"

namespace gnm {

// The authors' deployment conversion (drive-any-robot), the baseline: take waypoint
// `waypoint_index`, scale x, y by max_v / frame_rate to metres (dx, dy), DT = 1 / frame_rate,
// v = dx / DT, w = atan(dy / dx) / DT; when dx ~ 0: v = 0 and w = sign(dy) * pi / (2 DT), and
// when dy ~ 0 too, turn toward the predicted heading (w = heading / DT). v is clipped to
// [0, max_v] (it never reverses), w to [-max_w, max_w]. vy is always 0.
class AuthorsController : public WaypointController {
 public:
  static constexpr double kEpsilon = 1e-8;  // metres: the authors' "dx ~ 0"

  explicit AuthorsController(int waypoint_index) : index_(waypoint_index) {}
  VelocityCommand compute(const std::vector<NormalisedWaypoint>& waypoints,
                          const RobotConfig& robot) const override;
  std::string name() const override { return "authors"; }

 private:
  int index_;
};

}  // namespace gnm
