#include "robots/controllers/holonomic_controller.h"

#include <cmath>

#include "core/errors.h"
#include "robots/controllers/command_limits.h"
#include "robots/controllers/make_controller.h"
#include "robots/controllers/waypoint_select.h"

namespace gnm {

VelocityCommand HolonomicController::compute(const std::vector<NormalisedWaypoint>& waypoints,
                                             const RobotConfig& robot) const {
  const NormalisedWaypoint& wp = selectWaypoint(waypoints, index_);
  const double scale = robot.metresPerWaypointUnit();
  const double horizon = static_cast<double>(index_ + 1) / robot.frame_rate;
  VelocityCommand cmd;
  cmd.v = gain_ * wp.x * scale / horizon;
  cmd.vy = gain_ * wp.y * scale / horizon;
  cmd.w = gain_ * std::atan2(wp.sin_yaw, wp.cos_yaw) / horizon;
  return clampCommand(cmd, robot, /*allow_reverse=*/true);
}

void registerHolonomicController(ControllerRegistry& registry) {
  ControllerEntry entry;
  entry.summary = "a proportional tracker that moves sideways (holonomic bases)";
  entry.keys = {"gain"};
  entry.make = [](const RobotConfig& robot) -> std::unique_ptr<WaypointController> {
    if (robot.drive != DriveType::kHolonomic)
      throw InputError(controllerKeyPrefix(robot) + "type: 'holonomic' needs drive: holonomic, " +
                       "this robot is " + toString(robot.drive) + " (use authors or pure_pursuit)");
    return std::make_unique<HolonomicController>(robot.controller.waypoint_index,
                                                 robot.controller.gain);
  };
  registry.add("holonomic", std::move(entry));
}

}  // namespace gnm
