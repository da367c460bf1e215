// Safety rules of a navigation run, one test each, on a fake robot: late frames, model failures
// (throws, NaN), lost -> recovery the drive allows -> give up, collisions, the time limit, an
// interrupt, clamping; and the run log they leave.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>

#include "mapping/node_embeddings.h"
#include "policy/navigator.h"
#include "policy/navigator_run.h"
#include "robots/controllers/authors_controller.h"
#include "robots/controllers/command_limits.h"
#include "tests/mapping/map_fixtures.h"
#include "tests/policy/fake_robot.h"

namespace gnm::test {
namespace {

class WildController : public WaypointController {
 public:
  VelocityCommand compute(const std::vector<NormalisedWaypoint>&,
                          const RobotConfig&) const override {
    return {100.0, 50.0, -100.0};
  }
  std::string name() const override { return "wild"; }
};

struct Scene {
  explicit Scene(std::vector<Place> robot_places = eastward(0, 0, 12),
                 RobotConfig cfg = testRobot(), const WaypointController* c = nullptr,
                 NavigatorOptions nav_options = {})
      : robot(cfg, std::move(robot_places)), authors(2) {
    ids = fake.addTraversal(eastward(0, 0, 12));
    embeddings = std::make_unique<NodeEmbeddings>(model, fake.map, fake.images);
    nav = std::make_unique<Navigator>(fake.map, fake.images, model, *embeddings, c ? *c : authors,
                                      robot.config(), nav_options);
    nav->setGoal(ids.back());
    options.safety.time_limit = 120;
    options.on_event = [this](const RunLogEvent& e) { events.push_back(e.kind); };
  }
  NavigationResult run() { return runNavigation(robot, *nav, options, nullptr); }
  bool sawEvent(const std::string& kind) const {
    return std::find(events.begin(), events.end(), kind) != events.end();
  }

  FakeMap fake;
  std::vector<NodeId> ids;
  FakeNavigatorModel model;
  FakeRobot robot;
  AuthorsController authors;
  std::unique_ptr<NodeEmbeddings> embeddings;
  std::unique_ptr<Navigator> nav;
  NavigationRunOptions options;
  std::vector<std::string> events;
};

bool onlyZeroCommands(const FakeRobot& r) {
  for (const auto& c : r.commands)
    if (c.v != 0 || c.vy != 0 || c.w != 0) return false;
  return true;
}

TEST(Safety, LateFramesStopTheRobotThenGiveUp) {
  Scene s;
  s.robot.frames_until = 6;  // a few frames, then the camera goes quiet
  const NavigationResult r = s.run();
  EXPECT_EQ(r.outcome, RunOutcome::kNoFrames) << r.reason;
  EXPECT_TRUE(s.sawEvent("frames_late"));
  EXPECT_EQ(s.robot.calls.back(), 's');
  // after the last frame: only stops, no more commands
  const auto last_c = s.robot.calls.find_last_of('c');
  ASSERT_NE(last_c, std::string::npos);
  EXPECT_GE(s.robot.calls.size() - last_c, 3u);
  EXPECT_TRUE(s.robot.last.v == 0 && s.robot.last.w == 0);
}

TEST(Safety, NoFramesAtAllGivesUpWithoutMoving) {
  Scene s;
  s.robot.frames_on = false;
  const NavigationResult r = s.run();
  EXPECT_EQ(r.outcome, RunOutcome::kNoFrames);
  EXPECT_TRUE(s.robot.commands.empty());
  EXPECT_GT(s.robot.stops, 0);
}

TEST(Safety, ModelThrowsStopsTheRobot) {
  Scene s;
  s.model.throw_predict = true;
  const NavigationResult r = s.run();
  EXPECT_EQ(r.outcome, RunOutcome::kModelFailure) << r.reason;
  EXPECT_TRUE(s.sawEvent("model_failure"));
  EXPECT_TRUE(onlyZeroCommands(s.robot));
  EXPECT_EQ(s.robot.calls.back(), 's');
  EXPECT_EQ(s.model.predictions, s.options.safety.model_failures_give_up);
}

TEST(Safety, NonFiniteModelOutputStopsTheRobot) {
  Scene s;
  s.model.nan_predict = true;
  const NavigationResult r = s.run();
  EXPECT_EQ(r.outcome, RunOutcome::kModelFailure) << r.reason;
  EXPECT_NE(r.reason.find("non-finite"), std::string::npos) << r.reason;
  EXPECT_TRUE(onlyZeroCommands(s.robot));
}

TEST(Safety, WaypointsThatTurnNaNMidRunStopTheRobot) {
  Scene s;
  s.model.nan_after = 3;  // it drove on three good answers first
  const NavigationResult r = s.run();
  EXPECT_EQ(r.outcome, RunOutcome::kModelFailure) << r.reason;
  EXPECT_NE(r.reason.find("non-finite"), std::string::npos) << r.reason;
  EXPECT_TRUE(s.sawEvent("model_failure"));
  bool moved = false;
  for (const auto& c : s.robot.commands) moved |= c.v != 0 || c.w != 0;
  EXPECT_TRUE(moved) << "the good answers should have driven it";
  EXPECT_TRUE(s.robot.last.v == 0 && s.robot.last.w == 0);
  EXPECT_EQ(s.robot.calls.back(), 's');
}

NavigatorOptions withoutStartSearch() {
  NavigatorOptions o;
  o.start_search_turn = 0;
  return o;
}

TEST(Safety, LostTurnsInPlaceThenGivesUp) {
  // Nothing there looks like the map; the start's own search is the next test's.
  Scene s(northward(50, 50, 5), testRobot(), nullptr, withoutStartSearch());
  s.options.safety.lost_steps = 4;
  s.options.safety.recovery_steps = 6;
  const NavigationResult r = s.run();
  EXPECT_EQ(r.outcome, RunOutcome::kLost) << r.reason;
  EXPECT_TRUE(s.sawEvent("recovery"));
  int turning = 0;
  for (const auto& c : s.robot.commands) {
    EXPECT_EQ(c.v, 0.0);
    if (c.w > 0) ++turning;
  }
  EXPECT_EQ(turning, 6);  // the recovery motion, recovery_steps of it
  EXPECT_EQ(s.robot.calls.back(), 's');
}

TEST(Safety, AStartThatShowsNoPlaceOfTheMapTurnsToLookBeforeAnythingElse) {
  Scene with(northward(50, 50, 5));
  with.options.safety.lost_steps = 4;
  with.options.safety.recovery_steps = 6;
  EXPECT_EQ(with.run().outcome, RunOutcome::kLost);
  Scene without(northward(50, 50, 5), testRobot(), nullptr, withoutStartSearch());
  without.options.safety.lost_steps = 4;
  without.options.safety.recovery_steps = 6;
  without.run();
  auto turning = [](const Scene& s) {
    int n = 0;
    for (const auto& c : s.robot.commands) {
      EXPECT_EQ(c.v, 0.0);  // it never drove on a guess
      n += c.w > 0;
    }
    return n;
  };
  EXPECT_GT(turning(with), turning(without) + 6);  // the search came first, then the recovery
  EXPECT_EQ(with.robot.calls.back(), 's');
}

TEST(Safety, LostAckermannBacksUpInstead) {
  Scene s(northward(50, 50, 5), testRobot(DriveType::kAckermann));
  s.options.safety.lost_steps = 2;
  s.options.safety.recovery_steps = 3;
  const NavigationResult r = s.run();
  EXPECT_EQ(r.outcome, RunOutcome::kLost);
  int backing = 0;
  for (const auto& c : s.robot.commands) {
    EXPECT_EQ(c.w, 0.0);
    if (c.v < 0) ++backing;
  }
  EXPECT_EQ(backing, 3);
}

TEST(Safety, RecoveryEndsWhenLocalisedAgain) {
  // Lost for a while (unknown places), then back on the map.
  std::vector<Place> places = northward(50, 50, 1);
  for (int i = 0; i < 3; ++i) places.push_back({50, 50, 1});
  Scene s(places);
  s.options.safety.lost_steps = 1;
  s.options.safety.recovery_steps = 100;
  SafetyMonitor m(s.robot.config(), s.options.safety);
  EXPECT_EQ(m.localised(true), SafetyMonitor::Mode::kRecovering);
  EXPECT_EQ(m.localised(true), SafetyMonitor::Mode::kRecovering);
  EXPECT_EQ(m.localised(false), SafetyMonitor::Mode::kDriving);
  EXPECT_EQ(m.lostSteps(), 0);
}

TEST(Safety, CollisionStopsTheRun) {
  Scene s;
  s.robot.collide_at_frame = 6;
  const NavigationResult r = s.run();
  EXPECT_EQ(r.outcome, RunOutcome::kCollision) << r.reason;
  EXPECT_NE(r.reason.find("bumped a wall"), std::string::npos);
  EXPECT_EQ(s.robot.calls.back(), 's');
}

TEST(Safety, ADriverFaultEndsTheRunWithItsReasonAndTheRobotStopped) {
  Scene s;
  s.robot.fault_at_frame = 8;
  const NavigationResult r = s.run();
  EXPECT_EQ(r.outcome, RunOutcome::kRobotFault) << r.reason;
  EXPECT_NE(r.reason.find("the bridge exited"), std::string::npos) << r.reason;
  EXPECT_EQ(s.robot.calls.back(), 's');
}

TEST(Safety, TimeLimitStopsTheRun) {
  Scene s;
  s.model.forward = 0;  // waypoints at the robot: it never moves
  s.options.safety.time_limit = 3.0;
  const NavigationResult r = s.run();
  EXPECT_EQ(r.outcome, RunOutcome::kTimeLimit) << r.reason;
  EXPECT_NEAR(r.duration, 3.0, 0.26);
  EXPECT_EQ(s.robot.calls.back(), 's');
}

TEST(Safety, InterruptStopsTheRobotFirst) {
  Scene s;
  std::atomic<bool> stop{false};
  s.options.interrupt = &stop;
  int steps = 0;
  s.options.on_step = [&](const RunLogStep&, const NavigatorStep&) {
    if (++steps == 2) stop = true;
  };
  const NavigationResult r = s.run();
  EXPECT_EQ(r.outcome, RunOutcome::kInterrupted);
  EXPECT_EQ(r.steps, 2u);
  EXPECT_EQ(s.robot.calls.back(), 's');
}

TEST(Safety, CommandsAreClampedToTheLimits) {
  WildController wild;
  Scene s(eastward(0, 0, 12), testRobot(), &wild);
  s.options.safety.time_limit = 2.0;
  s.run();
  ASSERT_FALSE(s.robot.commands.empty());
  bool moved = false;
  for (const auto& c : s.robot.commands) {
    EXPECT_TRUE(withinLimits(c, s.robot.config())) << c.v << " " << c.vy << " " << c.w;
    moved = moved || c.v > 0;
  }
  EXPECT_TRUE(moved);
}

TEST(Safety, ExceptionsStillStopTheRobot) {
  Scene s;
  s.options.on_step = [](const RunLogStep&, const NavigatorStep&) {
    throw std::runtime_error("observer failed");
  };
  EXPECT_THROW(s.run(), std::runtime_error);
  EXPECT_EQ(s.robot.calls.back(), 's');
}

TEST(RunLog, WritesAndReadsBack) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(GNM_TEST_TMP) / "run_log_unit";
  fs::remove_all(dir);
  Scene s;
  RunLogMeta meta;
  meta.robot = "fake";
  meta.map = "in-memory";
  meta.goal_kind = "node";
  meta.goal_value = std::to_string(s.ids.back());
  meta.goal_node = s.ids.back();
  meta.frame_rate = 4;
  meta.frames = true;
  RunLog log(dir, meta);
  s.options.log_frames = true;
  s.options.annotate = [](RunLogStep& st) {
    st.true_pose = Pose2(1, 2, 0.5);
    st.taught_pose = Pose2(0.5, 0.1, 0.2);
    st.mount_yaw = 0.03;
    st.parallax = Pose2(0.1, -0.2, 0.05);
    st.parallax_motion = true;
  };
  const NavigationResult r = runNavigation(s.robot, *s.nav, s.options, &log);  // finishes it
  const RunLogData d = RunLog::read(dir);
  EXPECT_EQ(d.meta.outcome, "reached");
  EXPECT_EQ(d.meta.goal_node, s.ids.back());
  EXPECT_EQ(d.steps.size(), r.steps);
  EXPECT_EQ(d.meta.steps, r.steps);
  ASSERT_FALSE(d.steps.empty());
  ASSERT_TRUE(d.steps[0].true_pose);
  EXPECT_NEAR(d.steps[0].true_pose->y(), 2.0, 1e-9);
  ASSERT_TRUE(d.steps[0].taught_pose && d.steps[0].parallax);
  EXPECT_NEAR(d.steps[0].mount_yaw, 0.03, 1e-9);
  EXPECT_NEAR(d.steps[0].parallax->y(), -0.2, 1e-9);
  EXPECT_TRUE(d.steps[0].parallax_motion);
  EXPECT_TRUE(d.steps[0].node);
  EXPECT_EQ(d.events.front().kind, "start");
  EXPECT_EQ(d.events.back().kind, "reached");
  EXPECT_TRUE(fs::exists(dir / "frames"));
  EXPECT_FALSE(fs::is_empty(dir / "frames"));
  EXPECT_THROW(RunLog(dir, meta), InputError);  // not empty: never overwritten
}

}  // namespace
}  // namespace gnm::test
