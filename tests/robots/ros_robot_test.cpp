// The ros driver against a real ROS 1 master and a real publisher process on loopback.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#ifdef GNM_HAVE_ROS

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include "robots/drivers/child_process.h"
#include "robots/drivers/ros_robot.h"
#include "tests/robots/driver_test_support.h"
#include "tests/robots/ros_world.h"
#include "tests/support/run_gnm.h"

namespace gnm {
namespace {

using ::testing::HasSubstr;

using test::freeTcpPort;
using test::RosWorld;

TEST(RosRobot, ImagesOdometryInTwistOut) {
  RosWorld world("ros_flow");
  {
    RosRobot robot(world.config());
    robot.start();
    const auto f = robot.nextFrame(5.0);
    ASSERT_TRUE(f);
    EXPECT_EQ(f->image.size(), cv::Size(32, 24));
    // rgb8 red on the left becomes BGR (0, 0, 255): converted, not reshaped.
    const cv::Vec3b left = f->image.at<cv::Vec3b>(12, 3);
    const cv::Vec3b right = f->image.at<cv::Vec3b>(12, 28);
    EXPECT_EQ(left, cv::Vec3b(0, 0, 255));
    EXPECT_EQ(right, cv::Vec3b(255, 0, 0));
    EXPECT_TRUE(test::eventually([&] { return std::abs(robot.odometry().x() - 1.5) < 1e-9; }));
    EXPECT_NEAR(robot.odometry().y(), -0.5, 1e-9);
    EXPECT_NEAR(robot.odometry().yaw(), 0.3, 1e-9);
    robot.command({0.2, 0.0, -0.4});
    EXPECT_TRUE(test::eventually(
        [&] {
          return test::readText(world.log).find("twist 0.2000 0.0000 -0.4000") != std::string::npos;
        },
        5.0));
    // The watchdog: no command for 0.3 s, a zero twist follows.
    EXPECT_TRUE(test::eventually([&] {
      const std::string log = test::readText(world.log);
      const auto moved = log.find("twist 0.2000");
      return moved != std::string::npos &&
             log.find("twist 0.0000 0.0000 0.0000", moved) != std::string::npos;
    }));
  }
}

TEST(RosRobot, Mono16IsScaledNotReshaped) {
  RosWorld world("ros_mono16", "mono16");
  RosRobot robot(world.config());
  robot.start();
  const auto f = robot.nextFrame(5.0);
  ASSERT_TRUE(f);
  const cv::Vec3b left = f->image.at<cv::Vec3b>(12, 3);
  const cv::Vec3b right = f->image.at<cv::Vec3b>(12, 28);
  EXPECT_LT(left[0], 10);    // 1000 of 65535
  EXPECT_GT(right[0], 220);  // 60000 of 65535
  EXPECT_EQ(left[0], left[2]);
}

TEST(RosRobot, AMasterThatGoesAwayIsAFault) {
  RosWorld world("ros_master_gone");
  RosRobot robot(world.config());
  robot.start();
  ASSERT_TRUE(robot.nextFrame(5.0));
  world.master->terminate(0.0);
  try {
    for (int i = 0; i < 100; ++i) robot.nextFrame(0.5);
    FAIL() << "expected RobotFault";
  } catch (const RobotFault& e) {
    EXPECT_THAT(e.what(), HasSubstr("the ROS master at " + world.uri + " went away"));
  }
}

TEST(RosRobot, NoMasterIsAFaultWithinTheTimeout) {
  const int port = freeTcpPort();
  RosRobot robot(test::robotFrom("  type: ros\n  master_uri: http://127.0.0.1:" +
                                 std::to_string(port) + "\n  startup_timeout: 0.5\n"));
  try {
    robot.start();
    FAIL() << "expected RobotFault";
  } catch (const RobotFault& e) {
    EXPECT_THAT(e.what(), HasSubstr("no ROS master at"));
  }
}

}  // namespace
}  // namespace gnm

#else

TEST(RosRobot, NotBuilt) { GTEST_SKIP() << "gnm was built without roscpp: no ros driver"; }

#endif
