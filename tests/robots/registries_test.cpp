// The registries of drivers, controllers, teleop sources and world styles: each part is there
// under its name, and the robot-file loader takes its choices and keys from them.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/config_node.h"
#include "robots/controllers/make_controller.h"
#include "robots/driver_registry.h"
#include "robots/robot_config.h"
#include "robots/sim/world_generator.h"
#include "robots/teleop/make_teleop.h"

namespace gnm {
namespace {

using Names = std::vector<std::string>;

const std::string kRobot =
    "name: bot\ndrive: differential\nmax_v: 1\nmax_w: 1\nframe_rate: 4\n"
    "geometry: {radius: 0.3}\n"
    "camera: {width: 160, height: 120, model: pinhole, fov_deg: 90, mount_height: 0.3}\n";

RobotConfig robotWith(const std::string& extra) {
  return RobotConfig::fromNode(ConfigNode::parseString(kRobot + extra, "bot.yaml"));
}

std::string configErrorOf(const std::string& extra) {
  try {
    robotWith(extra);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Registries, EveryPartIsRegisteredUnderItsName) {
  EXPECT_EQ(driverRegistry().names(), (Names{"sim", "process", "tello", "ros"}));
  EXPECT_EQ(controllerRegistry().names(), (Names{"authors", "pure_pursuit", "holonomic"}));
  EXPECT_EQ(teleopRegistry().names(), (Names{"keyboard", "joystick", "path"}));
  EXPECT_EQ(sim::worldStyleRegistry().names(),
            (Names{"office", "corridors", "warehouse", "campus", "trail"}));
  EXPECT_EQ(teleopUsage(), "keyboard | joystick[:DEVICE] | path:FILE");
  for (const auto& name : driverRegistry().names())
    EXPECT_FALSE(driverRegistry().find(name)->summary.empty()) << name;
}

TEST(Registries, TheLoaderTakesEachDriversKeysFromItsEntry) {
  EXPECT_EQ(robotWith("driver: {type: tello, rc_max: 50}\n").driver.type, "tello");
  // A setting of another driver is an unknown key here, named with its line.
  EXPECT_NE(configErrorOf("driver: {type: process, rc_max: 50}\n").find("rc_max"),
            std::string::npos);
  // Only drivers whose frames can stall take a frame grace.
  EXPECT_NE(configErrorOf("driver: {type: sim, frame_grace: 1}\n").find("frame_grace"),
            std::string::npos);
  const std::string unknown = configErrorOf("driver: {type: carrier_pigeon}\n");
  EXPECT_NE(unknown.find("sim | process | tello | ros"), std::string::npos) << unknown;
}

TEST(Registries, EachControllerTakesOnlyItsOwnSettings) {
  EXPECT_DOUBLE_EQ(
      robotWith("controller: {type: pure_pursuit, lookahead: 0.5}\n").controller.lookahead, 0.5);
  EXPECT_NE(configErrorOf("controller: {type: authors, lookahead: 0.5}\n").find("lookahead"),
            std::string::npos);
  EXPECT_NE(configErrorOf("controller: {type: pure_pursuit, gain: 2}\n").find("gain"),
            std::string::npos);
}

}  // namespace
}  // namespace gnm
