// One behavioural suite every Robot driver passes (OMPL-style, as the controllers share one):
// the simulator, the process driver against the test bridge, the Tello driver against the fake
// Tello, and (built with roscpp) the ros driver against a real master and test node. Each case
// says how to see whether its base is moving; the suite does the rest.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "robots/drivers/process_robot.h"
#include "robots/drivers/tello_robot.h"
#ifdef GNM_HAVE_ROS
#include "robots/drivers/ros_robot.h"
#endif
#include "robots/sim/ground_truth.h"
#include "robots/sim/sim_robot.h"
#include "tests/robots/driver_test_support.h"
#include "tests/robots/fake_tello.h"
#include "tests/robots/ros_world.h"
#include "tests/robots/sim_test_worlds.h"
#include "tests/robots/test_bridge.h"

namespace gnm {
namespace {

// A driver under test with what stands on the other side of it.
struct DriverFixture {
  std::unique_ptr<Robot> robot;
  std::function<bool()> base_moving;  // what the base was last told, seen from its side
  std::function<void()> cut_link;     // after start(): the other side goes away
  std::shared_ptr<void> other_side;   // the fake or the bridge folder, kept alive
};

struct DriverCase {
  std::string name;
  std::function<DriverFixture()> make;
};

// The last velocity a log of "cmd V VY W" / "twist V VY W" lines says the base was sent.
bool lastLoggedMoving(const std::string& log, const std::string& word) {
  const std::string text = test::readText(log);
  const auto at = text.rfind(word + " ");
  if (at == std::string::npos) return false;
  double v = 0, vy = 0, w = 0;
  std::sscanf(text.c_str() + at + word.size(), "%lf %lf %lf", &v, &vy, &w);
  return v != 0 || vy != 0 || w != 0;
}

// The bridge's last base command, from its log: "cmd V VY W", or "stop" after it.
bool bridgeMoving(const std::string& log) {
  const std::string text = test::readText(log);
  const auto cmd = text.rfind("cmd "), stop = text.rfind("stop");
  if (stop != std::string::npos && (cmd == std::string::npos || stop > cmd)) return false;
  return lastLoggedMoving(log, "cmd");
}

std::vector<DriverCase> everyDriver() {
  std::vector<DriverCase> cases = {
      {"sim",
       [] {
         sim::SimOptions so;
         so.world = std::make_shared<const sim::World>(sim::test::wallAhead(8.0, 1.0));
         so.start = Pose2(0, 0, 0);
         DriverFixture f;
         f.robot = std::make_unique<sim::SimRobot>(sim::test::testRobot(), so);
         const GroundTruth* truth = groundTruthOf(*f.robot);
         f.base_moving = [truth] { return std::abs(truth->trueVelocity().v) > 1e-9; };
         return f;
       }},
      {"process",
       [] {
         auto bridge = std::make_shared<test::Bridge>(test::makeBridgeDir("driver_suite"));
         DriverFixture f;
         f.robot = std::make_unique<ProcessRobot>(test::robotFrom(
             test::processDriver(*bridge, test::withFrames(*bridge) + ", --die-after, 40")));
         f.base_moving = [bridge] { return bridgeMoving(bridge->log); };
         f.cut_link = [] {};  // the bridge exits by itself after 40 commands
         f.other_side = bridge;
         return f;
       }},
      {"tello",
       [] {
         auto tello = std::make_shared<test::FakeTello>();
         DriverFixture f;
         f.robot = std::make_unique<TelloRobot>(test::telloConfig(*tello, "  link_timeout: 0.3\n"));
         f.base_moving = [tello] {
           const std::string rc = tello->lastRc();
           return !rc.empty() && rc != "rc 0 0 0 0";
         };
         f.cut_link = [tello] { tello->stopState(); };
         f.other_side = tello;
         return f;
       }},
  };
#ifdef GNM_HAVE_ROS
  cases.push_back({"ros", [] {
                     auto world = std::make_shared<test::RosWorld>("driver_suite_ros");
                     DriverFixture f;
                     f.robot = std::make_unique<RosRobot>(world->config());
                     f.base_moving = [world] { return lastLoggedMoving(world->log, "twist"); };
                     f.cut_link = [world] { world->master->terminate(0.0); };
                     f.other_side = world;
                     return f;
                   }});
#endif
  return cases;
}

void PrintTo(const DriverCase& c, std::ostream* os) { *os << c.name; }

class EveryDriver : public ::testing::TestWithParam<DriverCase> {
 protected:
  // Takes frames while waiting, as a robot loop does (the simulator advances only then).
  static bool eventually(Robot& robot, const std::function<bool()>& pred) {
    return test::eventually([&] {
      try {
        robot.nextFrame(0.5);  // the simulator steps one period per call
      } catch (const RobotFault&) {
      }
      return pred();
    });
  }
};

TEST_P(EveryDriver, FramesComeAtTheConfiguredSizeWithRisingStamps) {
  DriverFixture f = GetParam().make();
  f.robot->start();
  double last_stamp = -1;
  for (int i = 0; i < 3; ++i) {
    const auto frame = f.robot->nextFrame(5.0);  // a ros master takes a moment to connect
    ASSERT_TRUE(frame) << "frame " << i;
    EXPECT_EQ(frame->image.cols, f.robot->config().camera.width);
    EXPECT_EQ(frame->image.rows, f.robot->config().camera.height);
    EXPECT_GT(frame->stamp, last_stamp);
    last_stamp = frame->stamp;
    EXPECT_TRUE(std::isfinite(frame->odometry.x()) && std::isfinite(frame->odometry.yaw()));
  }
  f.robot->stop();
}

TEST_P(EveryDriver, ACommandMovesTheBaseAndStopZeroesIt) {
  DriverFixture f = GetParam().make();
  f.robot->start();
  f.robot->command({0.2, 0.0, 0.0});
  EXPECT_TRUE(eventually(*f.robot, [&] {
    f.robot->command({0.2, 0.0, 0.0});
    return f.base_moving();
  }));
  f.robot->stop();
  EXPECT_TRUE(eventually(*f.robot, [&] { return !f.base_moving(); }));
  f.robot->stop();  // stopping twice is fine
}

TEST_P(EveryDriver, TheWatchdogStopsABaseLeftWithoutCommands) {
  DriverFixture f = GetParam().make();
  f.robot->start();
  f.robot->command({0.2, 0.0, 0.0});
  ASSERT_TRUE(eventually(*f.robot, f.base_moving));
  // No further command: within the watchdog timeout (and a little) the base is zeroed.
  EXPECT_TRUE(eventually(*f.robot, [&] { return !f.base_moving(); }));
  f.robot->stop();
}

TEST_P(EveryDriver, TheOtherSideGoingAwayIsAFault) {
  DriverFixture f = GetParam().make();
  if (!f.cut_link) GTEST_SKIP() << GetParam().name << " has no other side to lose";
  f.robot->start();
  f.cut_link();
  bool faulted = false;
  for (int i = 0; i < 60 && !faulted; ++i) {
    try {
      f.robot->command({0.1, 0.0, 0.0});
      f.robot->nextFrame(0.5);
    } catch (const RobotFault&) {
      faulted = true;
    }
  }
  EXPECT_TRUE(faulted);
  bool fault_event = false;
  for (const auto& e : f.robot->pollEvents()) fault_event |= e.kind == RobotEvent::Kind::kFault;
  EXPECT_TRUE(fault_event);
  f.robot->command({0.1, 0.0, 0.0});  // commands after a fault go nowhere and do not throw
}

INSTANTIATE_TEST_SUITE_P(Drivers, EveryDriver, ::testing::ValuesIn(everyDriver()),
                         [](const ::testing::TestParamInfo<DriverCase>& info) {
                           return info.param.name;
                         });

}  // namespace
}  // namespace gnm
