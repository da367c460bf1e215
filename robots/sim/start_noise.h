#pragma once

#include <memory>

#include "core/pose.h"
#include "robots/robot.h"
#include "robots/robot_config.h"
#include "robots/sim/rng.h"
#include "robots/sim/sim_options.h"

namespace gnm::sim {

// How far from where it was meant to go a person puts a robot down: Gaussian, per axis.
struct StartNoise {
  double position = 0.1;  // metres, standard deviation per axis
  double yaw_deg = 5.0;   // degrees, standard deviation
};

// Draws tried for a start that overlaps nothing before `centre` itself is used.
inline constexpr int kStartDraws = 50;

// A simulated robot put down near `centre`: x, y and yaw drawn with `noise` from `rng` (in that
// order), redrawn while the robot would overlap something or leave the world, and `centre`
// itself on the last of `draws` tries, whose InputError (outside the world, inside an obstacle)
// is passed on. `options.start` is left at the pose used. The harness (cli/, eval/) places the
// robot this way; the navigator never sees the pose.
std::unique_ptr<Robot> makeRobotNear(const RobotConfig& robot, SimOptions& options,
                                     const Pose2& centre, const StartNoise& noise, Rng& rng,
                                     int draws = kStartDraws);

}  // namespace gnm::sim
