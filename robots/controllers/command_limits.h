#pragma once

#include "robots/robot.h"
#include "robots/robot_config.h"

namespace gnm {

// Clamps a command to a robot's limits: v to [-max_v, max_v] (to [0, max_v] when
// allow_reverse is false), vy to [-max_v, max_v] for holonomic bases and 0 for the others, w to
// [-max_w, max_w]; a holonomic (v, vy) longer than max_v is scaled onto it. Non-finite values
// become 0, so whatever reaches a driver is a number within the limits.
VelocityCommand clampCommand(const VelocityCommand& cmd, const RobotConfig& robot,
                             bool allow_reverse = true);

// Pure pursuit's arc, shared by the waypoint controller and the scripted-path teleop: the
// curvature of the circle through the robot and a point (x, y) ahead in its frame, 2y / d^2.
double pursuitCurvature(double x, double y);
// Along an arc of curvature k at up to `speed` (m/s): k clamped to the steering limit k_max,
// then the speed lowered so that |k| v stays within max_w. Returns (v, 0, k v).
VelocityCommand arcCommand(double k, double speed, double k_max, double max_w);

// Whether a command is within the robot's limits (with a small tolerance for rounding).
bool withinLimits(const VelocityCommand& cmd, const RobotConfig& robot);

}  // namespace gnm
