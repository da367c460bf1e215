// The application layer's shared pieces: one interrupt scope, flags read one way, and the
// teleoperated drive loop every recording uses.
#include <gtest/gtest.h>

#include <csignal>
#include <optional>
#include <string>

#include "app/interrupt_scope.h"
#include "app/robot_from_flags.h"
#include "app/teleop_drive.h"
#include "core/errors.h"
#include "robots/sim/sim_robot.h"
#include "tests/robots/sim_test_worlds.h"

namespace gnm::app {
namespace {

TEST(InterruptScope, ASignalSetsTheFlagAndTheOldHandlersComeBack) {
  void (*const before)(int) = std::signal(SIGTERM, SIG_IGN);
  {
    const InterruptScope scope;
    EXPECT_FALSE(scope.requested());
    EXPECT_THROW(InterruptScope{}, std::logic_error);  // one scope at a time
    std::raise(SIGTERM);
    EXPECT_TRUE(scope.requested());
    EXPECT_TRUE(scope.flag().load());
  }
  EXPECT_EQ(std::signal(SIGTERM, before), SIG_IGN);
  const InterruptScope again;  // a new scope starts unrequested
  EXPECT_FALSE(again.requested());
}

TEST(RobotFlags, PosesAndPointsAreReadOneWayWithTheFlagInErrors) {
  const Pose2 p = parsePoseFlag("1.5,-2,0.5", "--start");
  EXPECT_DOUBLE_EQ(p.x(), 1.5);
  EXPECT_DOUBLE_EQ(p.y(), -2);
  EXPECT_DOUBLE_EQ(p.yaw(), 0.5);
  EXPECT_EQ(parsePointFlag("3,4", "--to"), Eigen::Vector2d(3, 4));
  for (const char* bad : {"1,2", "1,2,3,4", "a,b,c", "1,2,nan", "1,2,3x", ""}) {
    try {
      parsePoseFlag(bad, "--start");
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--start '"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("x,y,yaw"), std::string::npos) << e.what();
    }
  }
}

TEST(RobotFlags, AStartWithoutAWorldIsRefused) {
  const RobotConfig robot = sim::test::testRobot();
  EXPECT_THROW(openRobot(robot, {"", "0,0,0", 1, std::nullopt}), InputError);
}

// Sends a fixed number of forward commands, then ends.
class CountedTeleop : public TeleopSource {
 public:
  explicit CountedTeleop(int commands) : left_(commands) {}
  std::optional<VelocityCommand> next(const Frame&) override {
    if (left_-- <= 0) return std::nullopt;
    return VelocityCommand{0.1, 0.0};
  }

 private:
  int left_;
};

struct SimulatedRobot {
  SimulatedRobot() {
    sim::SimOptions so;
    so.world = std::make_shared<const sim::World>(sim::test::wallAhead(5.0, 1.0));
    so.start = Pose2(0, 0, 0);
    robot = std::make_unique<sim::SimRobot>(sim::test::testRobot(), so);
    robot->start();
  }
  std::unique_ptr<Robot> robot;
};

TEST(TeleopDrive, EachFrameIsAnsweredUntilTheTeleopEnds) {
  SimulatedRobot sim;
  CountedTeleop teleop(5);
  int frames = 0, commanded = 0;
  TeleopDriveHooks hooks;
  hooks.on_frame = [&](const Frame&) -> std::optional<std::string> {
    ++frames;
    return std::nullopt;
  };
  hooks.after_command = [&](const Frame&) { ++commanded; };
  EXPECT_EQ(driveByTeleop(*sim.robot, teleop, hooks), "the teleop ended");
  EXPECT_EQ(commanded, 5);
  EXPECT_EQ(frames, 6);  // the sixth frame got no command
  sim.robot->stop();
}

TEST(TeleopDrive, AHookEndsTheDriveWithItsReason) {
  SimulatedRobot sim;
  CountedTeleop teleop(100);
  int commanded = 0;
  TeleopDriveHooks hooks;
  hooks.on_frame = [&](const Frame&) -> std::optional<std::string> {
    if (commanded == 3) return "the duration was reached";
    return std::nullopt;
  };
  hooks.after_command = [&](const Frame&) { ++commanded; };
  EXPECT_EQ(driveByTeleop(*sim.robot, teleop, hooks), "the duration was reached");
  EXPECT_EQ(commanded, 3);
  hooks.before_frame = [] { return std::optional<std::string>("interrupted"); };
  EXPECT_EQ(driveByTeleop(*sim.robot, teleop, hooks), "interrupted");
  EXPECT_EQ(commanded, 3);
  sim.robot->stop();
}

}  // namespace
}  // namespace gnm::app
