#include "robots/controllers/turn_in_place.h"

#include <algorithm>
#include <cmath>

namespace gnm {

VelocityCommand turnInPlaceIfStalled(const VelocityCommand& command,
                                     const std::vector<NormalisedWaypoint>& waypoints,
                                     const RobotConfig& robot) {
  constexpr double kStill = 1e-3;
  if (std::abs(command.v) > kStill || std::abs(command.vy) > kStill ||
      robot.drive == DriveType::kAckermann || waypoints.empty())
    return command;
  const NormalisedWaypoint& far = waypoints.back();
  if (std::hypot(far.x, far.y) * robot.metresPerWaypointUnit() < kStill) return command;
  const double heading = std::atan2(far.y, far.x);
  // A controller that already turns toward the target (its own turn in place) makes the call.
  if (std::abs(command.w) > kStill && (command.w > 0) == (heading > 0)) return command;
  VelocityCommand turn;
  turn.w = std::clamp(heading * robot.frame_rate / static_cast<double>(waypoints.size()),
                      -robot.max_w, robot.max_w);
  return turn;
}

}  // namespace gnm
