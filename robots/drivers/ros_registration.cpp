// The `ros` driver's entry, compiled in every build: its settings are checked the same way with
// or without roscpp, and a build without it says what to install when a ros robot is started.
#include "core/errors.h"
#include "robots/driver_registry.h"
#ifdef GNM_HAVE_ROS
#include "robots/drivers/ros_robot.h"
#endif

namespace gnm {

void registerRosDriver(DriverRegistry& registry) {
  DriverEntry entry;
  entry.summary = "ROS 1 topics: Twist out, Image and Odometry in";
  entry.keys = {"cmd_vel_topic", "image_topic", "odom_topic",     "master_uri",
                "node_name",     "camera",      "startup_timeout"};
#ifdef GNM_HAVE_ROS
  entry.make = [](const RobotConfig& c) { return std::make_unique<RosRobot>(c); };
  entry.validate = [entry](const RobotConfig& c) { validateByConstructing(entry, c); };
#else
  entry.make = [](const RobotConfig& c) -> std::unique_ptr<Robot> {
    throw InputError((c.file.empty() ? c.name : c.file) +
                     ": driver.type: 'ros' needs a gnm built with ROS (Debian's libroscpp-dev, "
                     "libsensor-msgs-dev, libnav-msgs-dev, libgeometry-msgs-dev, "
                     "libcv-bridge-dev; then reconfigure); or bridge ROS with the process driver "
                     "(examples/bridges/ros2_bridge.py)");
  };
#endif
  registry.add("ros", std::move(entry));
}

}  // namespace gnm
