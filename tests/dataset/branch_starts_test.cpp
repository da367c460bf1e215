// Where the branches of a drive start: a learner's own drive along a route (DAgger) and the
// expert's way back from a state, in a hand-built room.
#include "dataset/branch_starts.h"

#include <gtest/gtest.h>

#include "robots/sim/route_planner.h"
#include "tests/robots/sim_test_worlds.h"

namespace gnm {
namespace {

// An open 12 m room with a 1.6 m box at (1..2.6, 1..2.6).
std::shared_ptr<const sim::World> room() {
  static const auto w = std::make_shared<const sim::World>(
      sim::test::boxWorld({1, 1, 0, 2.6, 2.6, 1.0}, sim::test::kWallRed, -6, -6, 6, 6, 2.0, true));
  return w;
}

// A learner that always asks for the same waypoints (straight ahead, or an arc to the left).
class ConstantLearner : public Learner {
 public:
  explicit ConstantLearner(double left) : left_(left) {}
  int contextLength() const override { return 6; }
  std::vector<NormalisedWaypoint> waypoints(const std::vector<cv::Mat>& context,
                                            const cv::Mat& goal) override {
    EXPECT_EQ(context.size(), 6u);
    EXPECT_FALSE(goal.empty());
    ++calls;
    std::vector<NormalisedWaypoint> w;
    for (int k = 1; k <= 5; ++k) w.push_back({double(k), left_ * k * k, 1, 0});
    return w;
  }
  int calls = 0;

 private:
  double left_;
};

const RouteCurve kStraight({{-4, -3}, {4, -3}});  // 8 m along y = -3, clear of the box

TEST(BranchStarts, ALearnerThatFollowsTheRouteHandsOverStatesSpreadAlongIt) {
  const RobotConfig robot = sim::test::testRobot();
  const sim::RoutePlanner planner(*room(), robot);
  ConstantLearner straight(0.0);
  const LearnerDrive d = driveLearner(straight, room(), planner.map(), robot, kStraight, 0.4, 4,
                                      LearnerDriveOptions{});
  EXPECT_EQ(d.ended, "reached");
  EXPECT_GT(straight.calls, 10);
  EXPECT_GT(d.driven, 7.0);
  ASSERT_EQ(d.starts.size(), 4u);
  for (std::size_t i = 0; i < d.starts.size(); ++i) {
    const BranchStart& b = d.starts[i];
    EXPECT_EQ(b.lead_in.size(), std::size_t(kBranchContextFrames - 1));
    EXPECT_NEAR(b.state.y(), -3, 0.1);
    if (i > 0) EXPECT_GT(b.arc_length, d.starts[i - 1].arc_length);
  }
  EXPECT_NE(d.starts.back().origin.find("where its drive ended (reached)"), std::string::npos)
      << d.starts.back().origin;
}

TEST(BranchStarts, ALearnerThatLeavesTheRouteEndsItsDriveThereAndThatStateIsKept) {
  const RobotConfig robot = sim::test::testRobot();
  const sim::RoutePlanner planner(*room(), robot);
  ConstantLearner veering(0.05);  // circles to the left, off the route
  LearnerDriveOptions o;
  o.max_stray = 1.0;
  const LearnerDrive d = driveLearner(veering, room(), planner.map(), robot, kStraight, 0.4, 3, o);
  EXPECT_TRUE(d.ended == "strayed" || d.ended == "collision") << d.ended;
  ASSERT_FALSE(d.starts.empty());
  const BranchStart& last = d.starts.back();
  EXPECT_GT(std::abs(last.state.y() + 3), 0.5) << "the last state is where it left the route";
  EXPECT_NE(last.origin.find("where its drive ended"), std::string::npos) << last.origin;
}

TEST(BranchStarts, TheExpertGoesStraightBackWhereItCanAndPlansAroundWhatIsInTheWay) {
  const RobotConfig robot = sim::test::testRobot();
  const sim::RoutePlanner planner(*room(), robot);
  BranchStart near;
  near.state = Pose2(0, -2.5, 1.0);
  near.arc_length = 4;
  const auto direct = expertPath(near, kStraight, planner, robot.geometry.radius, 1);
  ASSERT_TRUE(direct);
  EXPECT_NEAR(direct->front().y(), -3, 1e-9) << "from the route's own place, pure pursuit closes";
  EXPECT_NEAR(direct->back().x(), 4, 1e-9);

  // Behind the box, seen from a route along y = 0.5 under it: the straight way back is blocked.
  const RouteCurve under({{-4, 0.5}, {4, 0.5}});
  BranchStart hidden;
  hidden.state = Pose2(1.8, 3.2, 0);
  hidden.arc_length = 5.8;
  const auto around = expertPath(hidden, under, planner, robot.geometry.radius, 1);
  ASSERT_TRUE(around);
  EXPECT_NEAR((around->front() - hidden.state.translation()).norm(), 0, 0.05)
      << "a planned path starts at the state";
  for (const auto& p : *around)
    EXPECT_TRUE(planner.map().discFree(p.x(), p.y(), 0.19)) << p.transpose();
  EXPECT_NEAR(around->back().x(), 4, 1e-9);
}

}  // namespace
}  // namespace gnm
