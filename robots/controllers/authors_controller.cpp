#include "robots/controllers/authors_controller.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "robots/controllers/command_limits.h"
#include "robots/controllers/make_controller.h"
#include "robots/controllers/waypoint_select.h"

namespace gnm {

VelocityCommand AuthorsController::compute(const std::vector<NormalisedWaypoint>& waypoints,
                                           const RobotConfig& robot) const {
  const NormalisedWaypoint& wp = selectWaypoint(waypoints, index_);
  const double scale = robot.metresPerWaypointUnit();
  const double dx = wp.x * scale, dy = wp.y * scale;
  const double dt = 1.0 / robot.frame_rate;
  VelocityCommand cmd;
  if (std::abs(dx) < kEpsilon) {
    if (std::abs(dy) < kEpsilon) {
      cmd.w = std::atan2(wp.sin_yaw, wp.cos_yaw) / dt;
    } else {
      cmd.w = (dy > 0 ? 1.0 : -1.0) * std::numbers::pi / (2.0 * dt);
    }
  } else {
    cmd.v = dx / dt;
    cmd.w = std::atan(dy / dx) / dt;
  }
  return clampCommand(cmd, robot, /*allow_reverse=*/false);
}

void registerAuthorsController(ControllerRegistry& registry) {
  ControllerEntry entry;
  entry.summary = "the authors' deployment: steer toward one waypoint, speed by its distance";
  entry.make = [](const RobotConfig& robot) {
    return std::make_unique<AuthorsController>(robot.controller.waypoint_index);
  };
  registry.add("authors", std::move(entry));
}

}  // namespace gnm
