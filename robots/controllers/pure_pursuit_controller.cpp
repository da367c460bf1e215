#include "robots/controllers/pure_pursuit_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "robots/controllers/command_limits.h"
#include "robots/controllers/make_controller.h"
#include "robots/controllers/waypoint_select.h"

namespace gnm {

double PurePursuitController::maxCurvature(const RobotConfig& robot) {
  if (robot.drive != DriveType::kAckermann || robot.geometry.wheelbase <= 0)
    return std::numeric_limits<double>::infinity();
  return std::tan(robot.geometry.max_steer_deg * std::numbers::pi / 180.0) /
         robot.geometry.wheelbase;
}

VelocityCommand PurePursuitController::compute(const std::vector<NormalisedWaypoint>& waypoints,
                                               const RobotConfig& robot) const {
  selectWaypoint(waypoints, index_);  // checks the index
  const double scale = robot.metresPerWaypointUnit();
  std::size_t j = static_cast<std::size_t>(index_);
  if (lookahead_ > 0) {
    while (j + 1 < waypoints.size() &&
           std::hypot(waypoints[j].x, waypoints[j].y) * scale < lookahead_)
      ++j;
  }
  const NormalisedWaypoint& wp = waypoints[j];
  const double x = wp.x * scale, y = wp.y * scale;
  const double horizon = static_cast<double>(j + 1) / robot.frame_rate;  // seconds
  const bool can_turn_in_place = robot.drive != DriveType::kAckermann;
  const double l2 = x * x + y * y;
  VelocityCommand cmd;
  if (std::sqrt(l2) < kEpsilon) {
    if (can_turn_in_place) cmd.w = std::atan2(wp.sin_yaw, wp.cos_yaw) / horizon;
    return clampCommand(cmd, robot, false);
  }
  const double phi = std::atan2(y, x);  // bearing of the target
  if (std::abs(phi) > std::numbers::pi / 2 && can_turn_in_place) {
    cmd.w = phi / horizon;
    return clampCommand(cmd, robot, false);
  }
  const double k_max = maxCurvature(robot);
  double k = pursuitCurvature(x, y);
  double arc = std::abs(phi) < 1e-9 ? std::sqrt(l2) : phi * std::sqrt(l2) / std::sin(phi);
  if (std::abs(phi) > std::numbers::pi / 2) {  // behind, ackermann: tightest forward arc
    k = (y >= 0 ? 1.0 : -1.0) * k_max;
    arc = std::sqrt(l2);
  }
  return clampCommand(arcCommand(k, std::min(robot.max_v, arc / horizon), k_max, robot.max_w),
                      robot, false);
}

void registerPurePursuitController(ControllerRegistry& registry) {
  ControllerEntry entry;
  entry.summary = "pure pursuit of a waypoint, within the base's turning radius";
  entry.keys = {"lookahead"};
  entry.make = [](const RobotConfig& robot) {
    return std::make_unique<PurePursuitController>(robot.controller.waypoint_index,
                                                   robot.controller.lookahead);
  };
  registry.add("pure_pursuit", std::move(entry));
}

}  // namespace gnm
