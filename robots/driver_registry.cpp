#include "robots/driver_registry.h"

namespace gnm {

const DriverRegistry& driverRegistry() {
  static const DriverRegistry registry = [] {
    DriverRegistry r("driver");
    registerSimDriver(r);
    registerProcessDriver(r);
    registerTelloDriver(r);
    registerRosDriver(r);
    return r;
  }();
  return registry;
}

void validateByConstructing(const DriverEntry& entry, const RobotConfig& config) {
  entry.make(config).reset();
}

}  // namespace gnm
