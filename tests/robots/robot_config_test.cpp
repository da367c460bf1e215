#include "robots/robot_config.h"

#include <gtest/gtest.h>

#include "robots/robot_catalog.h"

namespace gnm {
namespace {

TEST(RobotCatalog, EveryShippedRobotLoads) {
  RobotCatalog catalog({std::string(GNM_SOURCE_DIR) + "/examples/robots"});
  const auto files = catalog.files();
  ASSERT_GE(files.size(), 9u);
  for (const auto& f : files) {
    SCOPED_TRACE(f);
    const RobotConfig r = RobotConfig::load(f);
    EXPECT_FALSE(r.name.empty());
    EXPECT_FALSE(r.sources.empty()) << "each robot file says where its numbers come from";
    EXPECT_GT(r.metresPerWaypointUnit(), 0);
  }
  for (const char* name : {"locobot", "jackal", "tello", "vizbot", "turtlebot2", "rc_car", "spot",
                           "warthog", "atv"}) {
    EXPECT_NO_THROW(catalog.load(name)) << name;
  }
}

TEST(RobotConfig, AuthorsKeysKeepTheirMeaning) {
  const auto r = RobotCatalog({std::string(GNM_SOURCE_DIR) + "/examples/robots"}).load("locobot");
  EXPECT_DOUBLE_EQ(r.max_v, 0.2);
  EXPECT_DOUBLE_EQ(r.frame_rate, 4.0);
  EXPECT_DOUBLE_EQ(r.metresPerWaypointUnit(), 0.05);
  EXPECT_EQ(r.camera.width, 160);
  EXPECT_EQ(r.camera.height, 120);
}

TEST(RobotConfig, AckermannNeedsSteeringGeometry) {
  const std::string base =
      "name: car\ndrive: ackermann\nmax_v: 1\nmax_w: 1\nframe_rate: 4\n"
      "camera: {width: 160, height: 120, model: pinhole, fov_deg: 90, mount_height: 0.3}\n";
  EXPECT_THROW(RobotConfig::fromNode(ConfigNode::parseString(base + "geometry: {radius: 0.3}\n", "c")),
               ConfigError);
  const auto r = RobotConfig::fromNode(ConfigNode::parseString(
      base + "geometry: {radius: 0.3, wheelbase: 0.3, max_steer_deg: 25}\n", "c"));
  EXPECT_EQ(r.drive, DriveType::kAckermann);
  EXPECT_DOUBLE_EQ(r.geometry.max_steer_deg, 25);
}

TEST(RobotCatalog, UnknownNameListsWhereItLooked) {
  RobotCatalog catalog({"/tmp/nowhere"});
  try {
    catalog.resolve("no_such_robot");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/tmp/nowhere"), std::string::npos);
  }
}

}  // namespace
}  // namespace gnm
