#include "app/robot_from_flags.h"

#include <cmath>
#include <sstream>

#include "core/errors.h"
#include "robots/robot_factory.h"
#include "robots/sim/world.h"

namespace gnm::app {

std::vector<double> parseNumbersFlag(const std::string& text, std::size_t count,
                                     const std::string& flag, const std::string& what) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(cell, &used));
      if (used != cell.size() || !std::isfinite(v.back())) throw std::invalid_argument(cell);
    } catch (const std::exception&) {
      throw InputError(flag + " '" + text + "': expected " + what);
    }
  }
  if (v.size() != count) throw InputError(flag + " '" + text + "': expected " + what);
  return v;
}

Eigen::Vector2d parsePointFlag(const std::string& text, const std::string& flag) {
  const auto v = parseNumbersFlag(text, 2, flag, "x,y in metres (e.g. 2.5,4)");
  return {v[0], v[1]};
}

Pose2 parsePoseFlag(const std::string& text, const std::string& flag) {
  const auto v =
      parseNumbersFlag(text, 3, flag, "x,y,yaw (metres, metres, radians; e.g. 2.5,4,1.57)");
  return Pose2(v[0], v[1], v[2]);
}

void checkRobotFlags(const RobotFlags& flags) {
  if (flags.world.empty() && !flags.start.empty())
    throw InputError("--start needs --sim (a real robot starts where it stands)");
}

OpenedRobot openRobot(const RobotConfig& config, const RobotFlags& flags,
                      std::optional<Pose2> default_start) {
  checkRobotFlags(flags);
  OpenedRobot opened;
  if (flags.world.empty()) {
    opened.robot = makeRobot(config, nullptr);
    return opened;
  }
  sim::SimOptions& so = opened.sim.emplace();
  so.world = sim::World::loadShared(flags.world);
  so.seed = flags.seed;
  so.realtime = flags.realtime;
  so.start = !flags.start.empty() ? std::optional<Pose2>(parsePoseFlag(flags.start, "--start"))
                                  : default_start;
  opened.robot = makeRobot(config, &so);
  return opened;
}

}  // namespace gnm::app
