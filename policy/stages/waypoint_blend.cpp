#include "policy/stages/waypoint_blend.h"

#include <algorithm>
#include <cmath>

namespace gnm {

void WaypointBlend::turn(std::vector<NormalisedWaypoint>& waypoints, double angle) {
  const double c = std::cos(angle), sn = std::sin(angle);
  for (NormalisedWaypoint& w : waypoints) {
    const double x = w.x, y = w.y, wc = w.cos_yaw, ws = w.sin_yaw;
    w.x = c * x - sn * y;
    w.y = sn * x + c * y;
    w.cos_yaw = c * wc - sn * ws;
    w.sin_yaw = sn * wc + c * ws;
  }
}

void WaypointBlend::blend(std::vector<NormalisedWaypoint>& waypoints,
                          const std::vector<NormalisedWaypoint>& taught, double weight) {
  if (weight <= 0) return;
  const std::size_t n = std::min(waypoints.size(), taught.size());
  waypoints.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    NormalisedWaypoint& w = waypoints[k];
    const NormalisedWaypoint& t = taught[k];
    w.x = weight * t.x + (1 - weight) * w.x;
    w.y = weight * t.y + (1 - weight) * w.y;
    const double yaw =
        std::atan2(t.sin_yaw, t.cos_yaw) * weight + std::atan2(w.sin_yaw, w.cos_yaw) * (1 - weight);
    w.cos_yaw = std::cos(yaw);
    w.sin_yaw = std::sin(yaw);
  }
}

}  // namespace gnm
