// TaughtPathTracker on small hand-made traversals: the geometry and speed it replays, how
// odometry and the visual heading move its pose, and the paths it refuses.
#include "policy/taught_path.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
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

// Traversal 1: nodes 10-12 every 0.2 m along its own odometry, whose origin is another.
void addSecondTraversal(TopoMap& map) {
  for (int k = 0; k < 3; ++k) {
    MapNode n;
    n.id = 10 + k;
    n.image = "images/b" + std::to_string(k) + ".png";
    n.time = k;
    n.traversal = 1;
    n.odometry = Pose2(7, 7, 1.0) * Pose2(0.2 * k, 0, 0);
    map.addNode(n);
  }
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
  ASSERT_TRUE(tracker.predict(1, Pose2()).has_value());
  // Localised at node 1: the robot is taken to be halfway from node 0 to it (the model scores
  // the first node ahead nearest).
  EXPECT_NEAR(tracker.pose()->x(), 0.1, 1e-9);
  const auto step = tracker.propose(5);
  ASSERT_TRUE(step.has_value());
  EXPECT_NEAR(step->remaining, 1.9, 1e-9);
  ASSERT_EQ(step->waypoints.size(), 5u);
  // 0.2 m/s taught at 4 Hz: 0.05 m a period, in units of max_v / frame_rate = 0.1 m.
  for (std::size_t m = 0; m < 5; ++m) {
    EXPECT_NEAR(step->waypoints[m].x, 0.5 * static_cast<double>(m + 1), 1e-9);
    EXPECT_NEAR(step->waypoints[m].y, 0.0, 1e-9);
  }
  // A path that starts at its estimate: halfway back to the node before it in the traversal,
  // or at the node itself where the traversal starts.
  TaughtPathTracker first(map, robot());
  first.setPath(idsOf(map));
  first.predict(0, Pose2());
  EXPECT_NEAR(first.pose()->x(), 0.0, 1e-9);
  TaughtPathTracker later(map, robot());
  later.setPath({3, 4, 5, 6});
  later.predict(0, Pose2());
  EXPECT_NEAR(later.pose()->x(), -0.1, 1e-9);  // path frame: node 3 at the origin
}

TEST(TaughtPath, OdometryCarriesThePoseAndTheWaypointsLeadBackToTheLine) {
  const TopoMap map = straightMap(11);
  TaughtPathTracker tracker(map, robot());
  tracker.setPath(idsOf(map));
  tracker.predict(1, Pose2(5, 5, 1.0));  // odometry has its own origin; the pose starts at 0.1
  // 0.35 m forward and 0.1 m to the left, in the odometry frame.
  const Pose2 moved = Pose2(5, 5, 1.0) * Pose2(0.35, 0.1, 0);
  tracker.predict(1, moved);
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
  tracker.predict(1, Pose2());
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

TEST(TaughtPath, ASidewaysFixMovesThePoseAcrossThePathByItsCertainty) {
  const TopoMap map = straightMap(11);
  TaughtPathTracker tracker(map, robot());
  tracker.setPath(idsOf(map));
  tracker.predict(1, Pose2());  // at x 0.1 on the line, 0.1 m sideways uncertainty
  // The images say the robot is 0.2 m left of node 1, and a little ahead of it: only the
  // sideways part moves the pose, and a sharp fix moves it nearly all the way.
  tracker.correctLateral(1, Pose2(0.15, 0.2, 0.0), 0.01);
  EXPECT_NEAR(tracker.pose()->x(), 0.1, 1e-9);
  EXPECT_NEAR(tracker.pose()->y(), 0.2 * 0.01 / (0.01 + 0.0001), 1e-9);
  const double after_sharp = tracker.pose()->y();
  // Back to the right, gently: the offset goes over lateral_return (1 m), a quarter of it by
  // the fifth waypoint (0.25 m on, in units of 0.1 m).
  auto step = tracker.propose(5);
  for (const NormalisedWaypoint& w : step->waypoints) EXPECT_LT(w.y, 0.0);
  EXPECT_NEAR(step->waypoints[4].y, -0.25 * after_sharp / 0.1, 1e-9);
  // A vague fix back on the line moves it little; one past max_fix_innovation not at all.
  tracker.correctLateral(1, Pose2(0.0, 0.0, 0.0), 0.5);
  EXPECT_LT(after_sharp - tracker.pose()->y(), 0.01);
  EXPECT_GT(after_sharp - tracker.pose()->y(), 0.0);
  const double before = tracker.pose()->y();
  tracker.correctLateral(1, Pose2(0.0, -0.9, 0.0), 0.01);
  EXPECT_EQ(tracker.pose()->y(), before);
  // Driving makes the sideways estimate uncertain again: the same vague fix then moves it more.
  tracker.predict(1, Pose2(1.0, 0, 0));
  const double driven = tracker.pose()->y();
  tracker.correctLateral(5, Pose2(0.0, 0.0, 0.0), 0.5);
  EXPECT_GT(driven - tracker.pose()->y(), after_sharp - before);
}

TEST(TaughtPath, AHolonomicBaseReturnsToTheLineOverHalfTheDistance) {
  const TopoMap map = straightMap(11);
  RobotConfig holonomic = robot();
  holonomic.drive = DriveType::kHolonomic;
  for (const RobotConfig& r : {robot(), holonomic}) {
    TaughtPathTracker tracker(map, r);
    tracker.setPath(idsOf(map));
    tracker.predict(1, Pose2());
    tracker.correctLateral(1, Pose2(0.0, 0.2, 0.0), 0.01);
    const double offset = tracker.pose()->y();
    const auto step = tracker.propose(5);
    ASSERT_TRUE(step.has_value());
    // The fifth waypoint is 0.25 m on: a quarter of the way back over 1 m, half over 0.5 m.
    const double back = r.drive == DriveType::kHolonomic ? 0.5 : 0.25;
    EXPECT_NEAR(step->waypoints[4].y, -back * offset / 0.1, 1e-9) << toString(r.drive);
  }
}

TEST(TaughtPath, AFixAlongThePathIsAKalmanStepThatIgnoresWildOnes) {
  const TopoMap map = straightMap(11);
  TaughtPathTracker tracker(map, robot());
  tracker.setPath(idsOf(map));
  tracker.predict(1, Pose2());  // x 0.1, uniform over the 0.2 m before node 1, floor 0.05 m
  const double prior = 0.2 * 0.2 / 12 + 0.05 * 0.05;
  // The images put the robot 0.05 m past node 1 (x 0.25), to within 0.01 m.
  tracker.correctAlong(1, Pose2(0.05, 0.1, 0.0), 0.01);
  EXPECT_NEAR(tracker.pose()->x(), 0.1 + 0.15 * prior / (prior + 0.0001), 1e-9);
  EXPECT_NEAR(tracker.pose()->y(), 0.0, 1e-12);  // sideways is correctLateral's
  // A sharp fix 0.9 m away is a wrong one.
  const double before = tracker.pose()->x();
  tracker.correctAlong(1, Pose2(0.9, 0.0, 0.0), 0.01);
  EXPECT_EQ(tracker.pose()->x(), before);
}

TEST(TaughtPath, SidewaysFixesThatDriftEstimateTheCameraTurnOnItsMount) {
  // The camera is turned 0.087 rad (5 deg) left on its mount. The visual heading aligns the
  // camera with the node images, so the body runs 0.087 rad right of the line and drifts right
  // by that much a metre; odometry sees a straight drive, the bearing sees nothing wrong.
  const double mount = 0.087;
  const TopoMap map = straightMap(11);
  TaughtPathTracker tracker(map, robot());
  tracker.setPath(idsOf(map));
  const Pose2 start(0.1, 0.0, -mount);  // truth, path frame
  for (int k = 0; k <= 36; ++k) {
    const Pose2 truth = start * Pose2(0.05 * k, 0, 0);
    const std::size_t node = static_cast<std::size_t>(std::clamp(truth.x() / 0.2 + 0.5, 1.0, 10.0));
    tracker.predict(node, Pose2(0.05 * k, 0, 0));
    tracker.correctHeading(node, 0.0);  // the camera faces the node's way
    const Pose2 from_node = Pose2(0.2 * static_cast<double>(node), 0, 0).relative(truth);
    tracker.correctLateral(node, from_node, 0.02);
  }
  EXPECT_NEAR(tracker.mountYaw(), mount, 0.02);
  EXPECT_NEAR(tracker.pose()->yaw(), -mount, 0.02);  // the body's heading, not the camera's
  // A nominal camera on a straight drive: fixes on the line leave the estimate at zero.
  TaughtPathTracker nominal(map, robot());
  nominal.setPath(idsOf(map));
  for (int k = 0; k <= 36; ++k) {
    const Pose2 truth = Pose2(0.1 + 0.05 * k, 0, 0);
    const std::size_t node = static_cast<std::size_t>(std::clamp(truth.x() / 0.2 + 0.5, 1.0, 10.0));
    nominal.predict(node, Pose2(0.05 * k, 0, 0));
    nominal.correctHeading(node, 0.0);
    nominal.correctLateral(node, Pose2(0.2 * static_cast<double>(node), 0, 0).relative(truth),
                           0.02);
  }
  EXPECT_NEAR(nominal.mountYaw(), 0.0, 1e-9);
}

// Nodes `spacing` apart along x, at 0.2 m/s.
TopoMap spacedMap(int nodes, double spacing) {
  TopoMap map;
  for (int k = 0; k < nodes; ++k) {
    MapNode n;
    n.id = k;
    n.image = "images/" + std::to_string(k) + ".png";
    n.time = k * spacing / 0.2;
    n.odometry = Pose2(spacing * k, 0, 0);
    map.addNode(n);
  }
  return map;
}

TEST(TaughtPath, ALocaliserStepCorrectsByHowSharpTheMapIs) {
  // Eight steps where odometry and the localiser agree, then a 0.4 m disagreement: a dense map
  // (0.2 m between nodes) says where the robot is within 0.1 m and wins much of it, a sparse
  // one (2 m) within a metre and wins little.
  auto share = [](double spacing, std::size_t jump, double last_move) {
    const TopoMap map = spacedMap(30, spacing);
    TaughtPathTracker tracker(map, robot());
    tracker.setPath(idsOf(map));
    double odometry = 0;
    std::size_t estimate = 1;
    tracker.predict(estimate, Pose2());
    for (int k = 0; k < 8; ++k) tracker.predict(++estimate, Pose2(odometry += spacing, 0, 0));
    const double before = tracker.pose()->x() + last_move;
    tracker.predict(estimate + jump, Pose2(odometry + last_move, 0, 0));
    return (tracker.pose()->x() - before) / 0.4;
  };
  const double dense = share(0.2, 3, 0.2);   // the localiser 0.6 m on, odometry 0.2 m
  const double sparse = share(2.0, 1, 1.6);  // the localiser 2 m on, odometry 1.6 m
  EXPECT_GT(dense, 0.3);
  EXPECT_LT(dense, 1.0);
  EXPECT_GT(sparse, 0.0);
  EXPECT_LT(sparse, 0.7 * dense);  // about 0.21 against 0.44
}

TEST(TaughtPath, AnEstimateThatFallsBackChangesNothing) {
  const TopoMap map = straightMap(11);
  TaughtPathTracker tracker(map, robot());
  tracker.setPath(idsOf(map));
  tracker.predict(4, Pose2());  // at 0.7 m
  tracker.predict(2, Pose2(0.1, 0, 0));
  EXPECT_NEAR(tracker.pose()->x(), 0.8, 1e-9);
}

TEST(TaughtPath, AStrongEstimateFarBehindThePoseDoesNotPullItBack) {
  // The robot drove 2 m on odometry while the localiser stayed at node 1; then it names node 3,
  // ahead of node 1 but 1.6 m behind the pose: a look-alike (a warehouse's shelves), which
  // re-anchoring would make the robot drive again.
  const TopoMap map = straightMap(21);
  TaughtPathTracker tracker(map, robot());
  tracker.setPath(idsOf(map));
  for (int k = 0; k <= 40; ++k) tracker.predict(1, Pose2(0.05 * k, 0, 0));
  const double ahead = tracker.pose()->x();
  ASSERT_NEAR(ahead, 2.1, 1e-6);
  tracker.predict(3, Pose2(2.05, 0, 0));
  EXPECT_NEAR(tracker.pose()->x(), ahead + 0.05, 1e-6);
  // One far ahead of the pose still re-anchors it (the robot is not where odometry says).
  tracker.predict(20, Pose2(2.1, 0, 0));
  EXPECT_NEAR(tracker.pose()->x(), 3.9, 1e-6);  // halfway back to node 19
}

TEST(TaughtPath, DeadReckoningFollowsTheRobotAlongThePath) {
  const TopoMap map = straightMap(21);
  TaughtPathTracker tracker(map, robot());
  tracker.setPath(idsOf(map));
  tracker.predict(1, Pose2());  // at 0.1 m
  std::optional<std::size_t> nearest;
  for (int k = 1; k <= 29; ++k) nearest = tracker.deadReckon(Pose2(0.1 * k, 0, 0));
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

// A teach that starts by turning in place: the robot localised at its start (the path's first
// node, with a traversal before it, so "halfway back" lies behind the turn) is on the turn,
// not on the drive after it that passes near the same point facing the other way.
TEST(TaughtPath, ATurnInPlaceAtTheStartIsDrivenNotSkipped) {
  TopoMap map;
  auto add = [&](NodeId id, int traversal, double time, const Pose2& odometry) {
    MapNode n;
    n.id = id;
    n.image = "images/" + std::to_string(id) + ".png";
    n.time = time;
    n.traversal = traversal;
    n.odometry = odometry;
    map.addNode(n);
  };
  // Traversal 0: the return, ending at the start facing +x (its last two nodes 0.26 m apart).
  add(100, 0, 0, Pose2(-0.26, 0, 0));
  add(101, 0, 1, Pose2(0, 0, 0));
  // Traversal 1: turns in place from 0 to 134 degrees at the origin, then drives that way.
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  for (int k = 0; k < 6; ++k) add(k, 1, k, Pose2(0, 0, 22.4 * k * kDeg));
  for (int k = 6; k < 12; ++k)
    add(k, 1, k, Pose2(0.2 * (k - 5) * std::cos(134 * kDeg), 0.2 * (k - 5) * std::sin(134 * kDeg),
                       134 * kDeg));
  map.addEdge({101, 0, 0.0, EdgeKind::kManual, ""});
  TaughtPathTracker tracker(map, robot());
  std::vector<NodeId> path{101};
  for (NodeId k = 0; k < 12; ++k) path.push_back(k);
  tracker.setPath(path);
  ASSERT_TRUE(tracker.available());
  const auto reference = tracker.predict(0, Pose2());
  ASSERT_TRUE(reference.has_value());
  EXPECT_LT(*reference, 7u);  // a node of the turn (path index 0-6), not of the drive after it
  const auto step = tracker.propose(5);
  ASSERT_TRUE(step.has_value());
  // The whole drive is still ahead (the turn has no length): nothing of it was skipped.
  EXPECT_NEAR(step->remaining, 6 * 0.2, 1e-6);
}

TEST(TaughtPath, ALinkedEdgeJoinsTwoTraversalsAtOnePlace) {
  TopoMap map = straightMap(3, 0);
  addSecondTraversal(map);  // linked at its first node
  TaughtPathTracker tracker(map, robot());
  tracker.setPath({0, 1, 2, 10, 11, 12});
  ASSERT_TRUE(tracker.available());
  tracker.predict(1, Pose2());                            // halfway to node 1: 0.1 m along
  EXPECT_NEAR(tracker.propose(5)->remaining, 0.7, 1e-9);  // 0.3 + 0 (the link) + 0.4
}

TEST(TaughtPath, ALinkWithAPoseContinuesThroughIt) {
  TopoMap map = straightMap(3, 0);
  addSecondTraversal(map);
  // The link's images put node 10 0.3 m ahead of node 2 and 0.4 m to its left, turned 90 deg.
  MapEdge link{2, 10, 1.0, EdgeKind::kLinked, "m"};
  link.pose = EdgePose{Pose2(0.3, 0.4, std::numbers::pi / 2), 0.05, 0.02};
  map.addEdge(link);
  TaughtPathTracker tracker(map, robot());
  tracker.setPath({0, 1, 2, 10, 11, 12});
  ASSERT_TRUE(tracker.available());
  tracker.predict(1, Pose2());                            // halfway to node 1: 0.1 m along
  EXPECT_NEAR(tracker.propose(5)->remaining, 1.2, 1e-9);  // 0.3 + 0.5 (the link) + 0.4
}

TEST(TaughtPath, ALinkToANodeBehindDoesNotDoubleBack) {
  TopoMap map = straightMap(3, 0);
  addSecondTraversal(map);
  // The other traversal's node nearest this place was taken 0.13 m behind node 2, 0.02 m to its
  // left; its next node, 0.2 m on, is then 0.07 m ahead.
  MapEdge link{2, 10, 1.0, EdgeKind::kLinked, "m"};
  link.pose = EdgePose{Pose2(-0.13, 0.02, 0.0), 0.01, 0.01};
  map.addEdge(link);
  TaughtPathTracker tracker(map, robot());
  tracker.setPath({0, 1, 2, 10, 11, 12});
  ASSERT_TRUE(tracker.available());
  tracker.predict(2, Pose2());           // between nodes 1 and 2
  tracker.predict(2, Pose2(0.1, 0, 0));  // at node 2 by odometry
  const auto step = tracker.propose(5);
  ASSERT_TRUE(step.has_value());
  // 0.27 m of the second traversal ahead (0.4 m less the 0.13 m it started behind), and the
  // 0.02 m sideways; never back to node 10.
  EXPECT_NEAR(step->remaining, 0.02 + 0.27, 1e-6);
  for (const NormalisedWaypoint& w : step->waypoints) EXPECT_GE(w.x, 0.0);
  EXPECT_GT(step->waypoints.back().x, 0.5);
}

TEST(TaughtPath, SaysTheTurnThatFacesTheWayTheLastNodeWasTaught) {
  TopoMap map = straightMap(3, 0);
  TaughtPathTracker tracker(map, robot());
  EXPECT_FALSE(tracker.turnToEndHeading()) << "not tracking yet";
  tracker.setPath({0, 1, 2});
  tracker.predict(1, Pose2());
  ASSERT_TRUE(tracker.turnToEndHeading());
  EXPECT_NEAR(*tracker.turnToEndHeading(), 0.0, 1e-9);
  tracker.predict(1, Pose2(0, 0, 0.3));  // the robot turned 0.3 rad left by odometry
  EXPECT_NEAR(*tracker.turnToEndHeading(), -0.3, 1e-9);
}

TEST(TaughtPath, AWeakEstimateLeansLessAndNeverReanchors) {
  // The robot drives 1 m with the localiser in step, then the localiser claims a node 2 m on.
  auto after = [](bool weak) {
    const TopoMap map = straightMap(31);
    TaughtPathTracker tracker(map, robot());
    tracker.setPath(idsOf(map));
    tracker.predict(1, Pose2());  // at 0.1 m
    for (int k = 1; k <= 5; ++k) tracker.predict(1 + k, Pose2(0.2 * k, 0, 0));
    tracker.predict(16, Pose2(1.0, 0, 0), weak);  // node 16 at 3.2 m: 2 m ahead of 1.1 m
    return tracker.pose()->x();
  };
  EXPECT_NEAR(after(false), 3.1, 1e-9);  // re-anchored halfway to the node before
  const double weak = after(true);
  EXPECT_GT(weak, 1.1);  // still moved toward it by the filter
  EXPECT_LT(weak, 1.6);
}

TEST(TaughtPath, APoseFixedByTheImagesIgnoresAFarEstimateUntilTheFixesStop) {
  // The robot drives 1 m with the localiser in step and a fix along the path at 0.6 m; then a
  // strong estimate claims a node 2 m on, which would re-anchor a pose without fixes.
  const TopoMap map = straightMap(31);
  TaughtPathTracker tracker(map, robot());
  tracker.setPath(idsOf(map));
  tracker.predict(1, Pose2());  // at 0.1 m
  for (int k = 1; k <= 5; ++k) {
    tracker.predict(1 + k, Pose2(0.2 * k, 0, 0));
    if (k == 3) tracker.correctAlong(3, Pose2(0.1, 0.0, 0.0), 0.02);  // 0.1 m past node 3
  }
  const double x = tracker.pose()->x();
  tracker.predict(16, Pose2(1.0, 0, 0));  // 0.4 m since the fix
  EXPECT_EQ(tracker.pose()->x(), x);
  // Without fixes for fix_holds metres, the same claim re-anchors.
  for (int k = 6; k <= 10; ++k) tracker.predict(6, Pose2(0.2 * k, 0, 0));
  tracker.predict(21, Pose2(2.0, 0, 0));  // node 21 at 4.2 m: halfway back is 4.1 m
  EXPECT_NEAR(tracker.pose()->x(), 4.1, 1e-9);
}

TEST(TaughtPath, ANewPathKeepsThePoseWhereTheMapJoinsThem) {
  const TopoMap map = straightMap(11);
  TaughtPathTracker tracker(map, robot());
  auto drive = [&] {
    tracker.setPath(idsOf(map));
    tracker.predict(1, Pose2());  // at 0.1 m
    for (int k = 1; k <= 4; ++k) tracker.predict(1 + k, Pose2(0.1 * k, 0, 0));
    return tracker.pose()->x();  // on the first path, node 0 at the origin
  };
  const double x = drive();
  // A replan from node 4 on: the same traversal, node 4 at the origin.
  tracker.setPath({4, 5, 6, 7, 8, 9, 10});
  ASSERT_TRUE(tracker.pose().has_value());
  EXPECT_NEAR(tracker.pose()->x(), x - 0.8, 1e-9);
  // A path the robot's nearest node is not on, but its traversal is: through the odometry.
  tracker.setPath({6, 7, 8, 9, 10});
  ASSERT_TRUE(tracker.pose().has_value());
  EXPECT_NEAR(tracker.pose()->x(), x - 1.2, 1e-9);
  // A strong estimate far from the carried pose is believed: the robot was moved.
  tracker.predict(4, Pose2(0.4, 0, 0));  // node 10: halfway back to node 9 is 0.7 m on
  EXPECT_NEAR(tracker.pose()->x(), 0.7, 1e-9);
  // An empty path forgets.
  drive();
  tracker.setPath({});
  tracker.setPath(idsOf(map));
  EXPECT_FALSE(tracker.pose().has_value());
}

}  // namespace
}  // namespace gnm
