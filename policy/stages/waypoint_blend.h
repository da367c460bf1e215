#pragma once

#include <optional>
#include <vector>

#include "robots/controllers/waypoint_controller.h"

namespace gnm {

struct WaypointBlendOptions {
  double bearing_gain = 1.0;        // 0: the model's waypoints are not turned
  double taught_path_weight = 1.0;  // 0: the GNM's waypoints alone
};

// Stage "waypoints" of the navigator: what the controller is given. The GNM's waypoints,
// turned by the visual bearing to the subgoal's image times bearing_gain (a sim-trained
// waypoint head can be blind to the goal: it continues the context's motion), then blended with
// the taught path's (the recorded odometry's shape and speed, replayed from the dead-reckoned
// pose): taught_path_weight from the taught path, the rest from the GNM.
class WaypointBlend {
 public:
  using Options = WaypointBlendOptions;
  explicit WaypointBlend(Options options = {}) : options_(options) {}

  // Whether a bearing is worth measuring at this blend weight.
  bool wantsBearing(double weight) const { return weight < 1 && options_.bearing_gain > 0; }
  // The bearing the waypoints are turned by (rad, + left) for a measured one.
  double turnFor(double measured) const { return options_.bearing_gain * measured; }
  static void turn(std::vector<NormalisedWaypoint>& waypoints, double angle);
  // `weight` of `taught` (positions and headings), the rest of `waypoints`; as many waypoints as
  // both have.
  static void blend(std::vector<NormalisedWaypoint>& waypoints,
                    const std::vector<NormalisedWaypoint>& taught, double weight);

 private:
  Options options_;
};

}  // namespace gnm
