#include "robots/drivers/tello_robot.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/videoio.hpp>

#include "robots/drivers/udp_socket.h"
#include "tests/robots/driver_test_support.h"
#include "tests/robots/fake_tello.h"
#include "tests/support/run_gnm.h"

namespace gnm {
namespace {

using test::telloConfig;

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// The fault start() raises ("" and a test failure when it starts).
std::string startFault(TelloRobot& robot) {
  try {
    robot.start();
  } catch (const RobotFault& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected RobotFault";
  return "";
}

TEST(TelloRobot, TalksTheSdkSequenceAndLandsOnExit) {
  test::FakeTello tello;
  {
    TelloRobot robot(telloConfig(tello));
    robot.start();
    EXPECT_THAT(tello.sdkCommands(), ElementsAre("command", "streamon", "takeoff"));
    EXPECT_EQ(robot.battery(), 87);
    const auto f = robot.nextFrame(2.0);
    ASSERT_TRUE(f);
    EXPECT_EQ(f->image.size(), cv::Size(32, 24));
    // Half speed forward, a quarter left, turning left (counter-clockwise) at half rate: the
    // SDK's a (right) is -vy, d (clockwise) is -w; altitude is held (c = 0).
    robot.command({0.25, 0.125, 0.5});
    EXPECT_TRUE(test::eventually([&] { return tello.lastRc() == "rc -25 50 0 -50"; }));
    robot.command({5.0, 0.0, 0.0});  // clamped to max_v: full stick
    EXPECT_TRUE(test::eventually([&] { return tello.lastRc() == "rc 0 100 0 0"; }));
    // rc goes out at the frame rate while the command holds.
    const auto before = tello.received().size();
    robot.command({0.1, 0.0, 0.0});
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    robot.command({0.1, 0.0, 0.0});
    EXPECT_GE(tello.received().size() - before, 2u);
    // Yaw from the state port, relative to where it started.
    EXPECT_NEAR(robot.odometry().yaw(), 0.0, 1e-6);
    robot.stop();
    EXPECT_TRUE(test::eventually([&] { return tello.lastRc() == "rc 0 0 0 0"; }));
  }
  const auto sdk = tello.sdkCommands();
  ASSERT_FALSE(sdk.empty());
  EXPECT_EQ(sdk[sdk.size() - 2], "land");
  EXPECT_EQ(sdk.back(), "streamoff");
}

TEST(TelloRobot, WatchdogTimeoutZeroesRc) {
  test::FakeTello tello;
  TelloRobot robot(telloConfig(tello));
  robot.start();
  robot.command({0.5, 0.0, 0.0});
  EXPECT_TRUE(test::eventually([&] { return tello.lastRc() == "rc 0 100 0 0"; }));
  // No command for 0.3 s: the driver holds zero, and keeps saying so at the frame rate.
  EXPECT_TRUE(test::eventually([&] { return tello.lastRc() == "rc 0 0 0 0"; }, 1.0));
  const auto n = tello.received().size();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_GT(tello.received().size(), n);
  EXPECT_EQ(tello.lastRc(), "rc 0 0 0 0");
  bool said = false;
  for (const auto& e : robot.pollEvents()) said |= e.message.find("watchdog") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST(TelloRobot, ATelloThatDoesNotAnswerIsAFault) {
  test::FakeTello tello({.answer = false});
  TelloRobot robot(telloConfig(tello, "", "0.3"));
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THAT(startFault(robot), HasSubstr("did not answer 'command' within 0.3 s"));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
  // It never took off, so it is not told to land.
  EXPECT_THAT(tello.sdkCommands(), ElementsAre("command"));
}

TEST(TelloRobot, ALostLinkLandsIt) {
  test::FakeTello tello;
  TelloRobot robot(telloConfig(tello, "  link_timeout: 0.3\n"));
  robot.start();
  robot.command({0.2, 0.0, 0.0});
  tello.stopState();
  EXPECT_TRUE(test::eventually([&] {
    const auto c = tello.sdkCommands();
    return !c.empty() && c.back() == "land";
  }));
  EXPECT_THROW(
      {
        for (int i = 0; i < 20; ++i) robot.nextFrame(0.5);
      },
      RobotFault);
  EXPECT_THAT(*robot.faultReason(), HasSubstr("the link is lost"));
}

TEST(TelloRobot, ALowBatteryDoesNotTakeOff) {
  test::FakeTello tello({.battery = 9});
  TelloRobot robot(telloConfig(tello));
  EXPECT_THAT(startFault(robot), HasSubstr("battery at 9%"));
  for (const auto& c : tello.sdkCommands()) EXPECT_NE(c, "takeoff");
}

TEST(TelloRobot, StateStringsParse) {
  const auto s = TelloState::parse(
      "mid:-1;x:0;y:0;z:0;mpry:0,0,0;pitch:1;roll:-2;yaw:-45;vgx:5;vgy:-3;vgz:0;templ:60;"
      "temph:62;tof:10;h:120;bat:64;baro:1.20;time:7;agx:0.00;agy:0.00;agz:-1000.00;\r\n");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->battery, 64);
  EXPECT_DOUBLE_EQ(s->yaw_deg, -45);
  EXPECT_DOUBLE_EQ(s->vgx, 5);
  EXPECT_DOUBLE_EQ(s->vgy, -3);
  EXPECT_DOUBLE_EQ(s->height_cm, 120);
  EXPECT_FALSE(TelloState::parse("ok"));
}

TEST(TelloRobot, OdometryIntegratesTheStateSpeeds) {
  test::FakeTello tello({.yaw_deg = 0.0, .vgx = 5});  // 0.5 m/s forward
  TelloRobot robot(telloConfig(tello, "  takeoff: false\n"));
  robot.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  EXPECT_GT(robot.odometry().x(), 0.1);
  EXPECT_NEAR(robot.odometry().y(), 0.0, 0.02);
}

TEST(TelloRobot, AStatePortInUseIsAFaultBeforeAnythingFlies) {
  test::FakeTello tello;
  const UdpSocket other_listener("0.0.0.0", tello.statePort());
  TelloRobot robot(telloConfig(tello));
  EXPECT_THAT(startFault(robot), HasSubstr("cannot listen on UDP"));
  EXPECT_TRUE(tello.sdkCommands().empty());
}

TEST(TelloRobot, ABadAddressIsAConfigError) {
  test::FakeTello tello;
  EXPECT_THROW(TelloRobot(test::robotFrom("  type: tello\n  address: tello.local\n", "holonomic")),
               ConfigError);
}

}  // namespace
}  // namespace gnm
