#include "robots/robot_factory.h"

#include "core/errors.h"
#include "robots/sim/sim_robot.h"

namespace gnm {

std::unique_ptr<Robot> makeRobot(const RobotConfig& config, const sim::SimOptions* sim) {
  const std::string where = config.file.empty() ? config.name : config.file;
  if (sim) return std::make_unique<sim::SimRobot>(config, *sim);
  if (config.driver.type == "sim")
    throw InputError(where + ": driver.type: 'sim' needs a world to simulate (give --sim W.ot)");
  throw InputError(where + ": driver.type: '" + config.driver.type +
                   "' is not available yet: only the simulator (driver type 'sim', or --sim "
                   "W.ot with any robot) exists; the process, tello and ros drivers arrive with "
                   "the hardware issue");
}

}  // namespace gnm
