// TaughtPathTracker on small hand-made traversals: the geometry and speed it replays, how
// odometry and the visual heading move its pose, and the paths it refuses.
#include "policy/taught_path.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace gnm {
namespace {

RobotConfig robot() {
  RobotConfig r;
  r.name = "test";
  r.max_v = 0.4;
  r.frame_rate = 4.0;
  return r;
}

// Nodes every 0.2 m along the x axis, one second apart (0.2 m/s); without odometry, the middle
// node has none.
TopoMap straightMap(int nodes, int traversal = 0, bool with_odometry = true) {
  TopoMap map;
  for (int k = 0; k < nodes; ++k) {
    MapNode n;
    n.id = k;
    n.image = "images/" + std::to_string(k) + ".png";
    n.time = k;
    n.traversal = traversal;
    if (with_odometry || k != nodes / 2) n.odometry = Pose2(0.2 * k, 0, 0);
    map.addNode(n);
  }
  return map;
}

std::vector<NodeId> idsOf(const TopoMap& map) {
  std::vector<NodeId> out;
  for (const auto& [id, n] : map.nodes()) out.push_back(id);
  return out;
}

TEST(TaughtPath, ReplaysTheTaughtSpeedAlongTheTaughtLine) {
  const TopoMap map = straightMap(11);
  TaughtPathTracker tracker(map, robot());
  tracker.setPath(idsOf(map));
  ASSERT_TRUE(tracker.available());
  ASSERT_TRUE(tracker.predict(0, Pose2()).has_value());
  const auto step = tracker.propose(5);
  ASSERT_TRUE(step.has_value());
  EXPECT_NEAR(step->remaining, 2.0, 1e-9);
  ASSERT_EQ(step->waypoints.size(), 5u);
  // 0.2 m/s taught at 4 Hz: 0.05 m a period, in units of max_v / frame_rate = 0.1 m.
  for (std::size_t m = 0; m < 5; ++m) {
    EXPECT_NEAR(step->waypoints[m].x, 0.5 * static_cast<double>(m + 1), 1e-9);
    EXPECT_NEAR(step->waypoints[m].y, 0.0, 1e-9);
  }
}

TEST(TaughtPath, OdometryCarriesThePoseAndTheWaypointsLeadBackToTheLine) {
  const TopoMap map = straightMap(11);
  TaughtPathTracker tracker(map, robot());
  tracker.setPath(idsOf(map));
  tracker.predict(0, Pose2(5, 5, 1.0));  // odometry has its own origin
  // 0.45 m forward and 0.1 m to the left, in the odometry frame.
  const Pose2 moved = Pose2(5, 5, 1.0) * Pose2(0.45, 0.1, 0);
  tracker.predict(0, moved);
  const auto step = tracker.propose(5);
  ASSERT_TRUE(step.has_value());
  EXPECT_NEAR(step->remaining, 1.55, 1e-9);
  EXPECT_EQ(step->reference, 2u);                                           // node 2 is at 0.4 m
  for (const NormalisedWaypoint& w : step->waypoints) EXPECT_LT(w.y, 0.0);  // back to the right
}

TEST(TaughtPath, TheVisualBearingSetsThenNudgesTheHeading) {
  const TopoMap map = straightMap(11);
  TaughtPathTracker tracker(map, robot());
  tracker.setPath(idsOf(map));
  tracker.predict(0, Pose2());
  // The node's image says: turn 0.2 rad left to face the way it faces.
  tracker.correctHeading(0, 0.2);
  EXPECT_NEAR(tracker.pose()->yaw(), -0.2, 1e-9);
  auto step = tracker.propose(5);
  for (const NormalisedWaypoint& w : step->waypoints) EXPECT_GT(w.y, 0.0);  // the line is left
  // Later measurements move it by heading_gain of the innovation; mismatches are ignored.
  tracker.correctHeading(0, 0.0);
  EXPECT_NEAR(tracker.pose()->yaw(), -0.2 + 0.3 * 0.2, 1e-9);
  tracker.correctHeading(0, 2.0);
  EXPECT_NEAR(tracker.pose()->yaw(), -0.14, 1e-9);
}

TEST(TaughtPath, ALocaliserStepPullsHalfTheAlongTrackOffset) {
  const TopoMap map = straightMap(11);
  TaughtPathTracker tracker(map, robot());
  tracker.setPath(idsOf(map));
  tracker.predict(0, Pose2());
  tracker.predict(0, Pose2(0.2, 0, 0));
  // The localiser says node 3 (0.6 m) while odometry says 0.2 m: halfway, 0.4 m.
  tracker.predict(3, Pose2(0.2, 0, 0));
  EXPECT_NEAR(tracker.pose()->x(), 0.4, 1e-9);
  // Farther than reanchor_distance: the localiser wins outright.
  tracker.predict(10, Pose2(0.2, 0, 0));
  EXPECT_NEAR(tracker.pose()->x(), 2.0, 1e-9);
}

TEST(TaughtPath, DeadReckoningFollowsTheRobotAlongThePath) {
  const TopoMap map = straightMap(21);
  TaughtPathTracker tracker(map, robot());
  tracker.setPath(idsOf(map));
  tracker.predict(0, Pose2());
  std::optional<std::size_t> nearest;
  for (int k = 1; k <= 30; ++k) nearest = tracker.deadReckon(Pose2(0.1 * k, 0, 0));
  ASSERT_TRUE(nearest.has_value());
  EXPECT_EQ(*nearest, 15u);  // 3 m along: beyond the window around the first estimate
  EXPECT_NEAR(tracker.propose(5)->remaining, 1.0, 1e-9);
}

TEST(TaughtPath, RefusesPathsItCannotReplay) {
  const TopoMap no_odometry = straightMap(5, 0, false);
  TaughtPathTracker a(no_odometry, robot());
  a.setPath(idsOf(no_odometry));
  EXPECT_FALSE(a.available());
  EXPECT_FALSE(a.predict(0, Pose2()).has_value());
  EXPECT_FALSE(a.propose(5).has_value());

  // Driving a traversal backwards faces away from every image.
  const TopoMap map = straightMap(5);
  TaughtPathTracker b(map, robot());
  b.setPath({4, 3, 2, 1, 0});
  EXPECT_FALSE(b.available());
  b.setPath({});
  EXPECT_FALSE(b.available());
}

TEST(TaughtPath, ALinkedEdgeJoinsTwoTraversalsAtOnePlace) {
  TopoMap map = straightMap(3, 0);
  // A second traversal whose odometry has another origin, linked at its first node.
  for (int k = 0; k < 3; ++k) {
    MapNode n;
    n.id = 10 + k;
    n.image = "images/b" + std::to_string(k) + ".png";
    n.time = k;
    n.traversal = 1;
    n.odometry = Pose2(7, 7, 1.0) * Pose2(0.2 * k, 0, 0);
    map.addNode(n);
  }
  TaughtPathTracker tracker(map, robot());
  tracker.setPath({0, 1, 2, 10, 11, 12});
  ASSERT_TRUE(tracker.available());
  tracker.predict(0, Pose2());
  EXPECT_NEAR(tracker.propose(5)->remaining, 0.8, 1e-9);  // 0.4 + 0 (the link) + 0.4
}

}  // namespace
}  // namespace gnm
