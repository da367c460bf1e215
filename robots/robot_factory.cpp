#include "robots/robot_factory.h"

#include "core/errors.h"
#include "robots/driver_registry.h"
#include "robots/sim/sim_robot.h"

namespace gnm {
namespace {

const DriverEntry& driverOf(const RobotConfig& config) {
  const DriverRegistry& drivers = driverRegistry();
  if (const DriverEntry* entry = drivers.find(config.driver.type)) return *entry;
  throw InputError((config.file.empty() ? config.name : config.file) +
                   ": driver.type: unknown driver '" + config.driver.type + "' (expected " +
                   drivers.listed() + ")");
}

}  // namespace

std::unique_ptr<Robot> makeRobot(const RobotConfig& config, const sim::SimOptions* sim) {
  if (sim) return std::make_unique<sim::SimRobot>(config, *sim);
  return driverOf(config).make(config);
}

void validateDriver(const RobotConfig& config) {
  const DriverEntry& entry = driverOf(config);
  if (entry.validate) entry.validate(config);
}

}  // namespace gnm
