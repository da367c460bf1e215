// The `sim` driver's entry. A robot file may name the simulator as its driver, but the simulator
// needs a world, so the robot itself is made from --sim (robots/robot_factory.h), never here:
// the entry holds its settings and the message, and links nothing of the simulator.
#include "core/errors.h"
#include "robots/driver_registry.h"

namespace gnm {

void registerSimDriver(DriverRegistry& registry) {
  DriverEntry entry;
  entry.summary = "the simulator (any robot file drives there with --sim)";
  entry.keys = {"realtime"};
  entry.can_stall = false;
  entry.make = [](const RobotConfig& c) -> std::unique_ptr<Robot> {
    throw InputError((c.file.empty() ? c.name : c.file) +
                     ": driver.type: 'sim' needs a world to simulate (give --sim W.ot)");
  };
  registry.add("sim", std::move(entry));
}

}  // namespace gnm
