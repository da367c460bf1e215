#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/pose.h"
#include "robots/robot.h"
#include "robots/robot_config.h"
#include "robots/sim/sim_options.h"

namespace gnm::app {

// Comma-separated numbers from a flag: exactly `count` finite ones, or an InputError naming the
// flag, its text and `what` is expected.
std::vector<double> parseNumbersFlag(const std::string& text, std::size_t count,
                                     const std::string& flag, const std::string& what);
// "x,y" in metres.
Eigen::Vector2d parsePointFlag(const std::string& text, const std::string& flag);
// "x,y,yaw" in metres and radians.
Pose2 parsePoseFlag(const std::string& text, const std::string& flag);

// Where the robot a command drives comes from: the simulator when a world is given, else the
// driver its robot file names.
struct RobotFlags {
  std::string world;  // --sim W.ot; empty: the real robot
  std::string start;  // --start x,y,yaw in the world; only with a world
  std::uint64_t seed = 1;
  // Simulated time follows the wall clock (a human at the controls); empty: as the robot
  // file's driver.realtime says.
  std::optional<bool> realtime;
};

struct OpenedRobot {
  std::unique_ptr<Robot> robot;        // not started
  std::optional<sim::SimOptions> sim;  // how it is simulated; empty on a real robot
  bool simulated() const { return sim.has_value(); }
};

// InputError for flags that contradict each other (a start without a world).
void checkRobotFlags(const RobotFlags& flags);

// The robot, simulated in flags.world at flags.start (else at `default_start`, else the
// world's first free pose) or else made by its driver. InputError for a start without a world
// or a world that cannot be read.
OpenedRobot openRobot(const RobotConfig& config, const RobotFlags& flags,
                      std::optional<Pose2> default_start = std::nullopt);

}  // namespace gnm::app
