// The navigator's stages one by one: the progress gate, the arrival check, the final approach,
// the waypoint blend and the step limit, each on its own inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "policy/stages/arrival_check.h"
#include "policy/stages/final_approach.h"
#include "policy/stages/progress_gate.h"
#include "policy/stages/start_search.h"
#include "policy/stages/step_limit.h"
#include "policy/stages/subgoal_selector.h"
#include "policy/stages/waypoint_blend.h"

namespace gnm {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// One traversal of `n` nodes 1 m apart, ids 0..n-1.
TopoMap straightRoute(int n) {
  TopoMap map;
  for (int k = 0; k < n; ++k) {
    MapNode node;
    node.id = k;
    node.image = "images/" + std::to_string(k) + ".png";
    node.odometry = Pose2(1.0 * k, 0, 0);
    map.addNode(node);
    if (k > 0) map.addEdge({k - 1, k, 1.0, EdgeKind::kTemporal, ""});
  }
  return map;
}

Localization at(NodeId node, double distance, std::vector<std::pair<NodeId, float>> scores = {}) {
  Localization loc;
  loc.node = node;
  loc.distance = distance;
  loc.scores = std::move(scores);
  return loc;
}

TEST(ProgressGate, TheFirstEstimateAnchorsAndOneTooFarAheadIsHeldBack) {
  const TopoMap map = straightRoute(6);
  ProgressGate gate({.slack = 0.5});
  gate.setPath(map, {0, 1, 2, 3, 4, 5});
  EXPECT_DOUBLE_EQ(gate.arcs()[5], 5.0);
  Localization first = at(1, 2.0);
  EXPECT_FALSE(gate.hold(first));
  gate.drove(0.3);
  // Node 4 is 3 m along from the anchor; 0.3 m driven + 0.5 m slack allows node 1 only; node 2
  // scored better than node 1 but is out of reach too.
  Localization jump = at(4, 1.0, {{1, 5.0f}, {2, 3.0f}, {4, 1.0f}});
  EXPECT_TRUE(gate.hold(jump));
  EXPECT_EQ(*jump.node, 1);
  EXPECT_DOUBLE_EQ(jump.distance, 5.0);
}

TEST(ProgressGate, LetsThroughWhatOdometryAllowsAndReanchorsBehind) {
  const TopoMap map = straightRoute(6);
  ProgressGate gate({.slack = 0.5});
  gate.setPath(map, {0, 1, 2, 3, 4, 5});
  Localization start = at(2, 1.0);
  gate.hold(start);
  gate.drove(1.7);
  Localization ahead = at(4, 1.0);  // 2 m ahead, 1.7 + 0.5 allowed
  EXPECT_FALSE(gate.hold(ahead));
  Localization behind = at(1, 1.0);  // behind the anchor: the robot is there
  EXPECT_FALSE(gate.hold(behind));
  Localization jump = at(3, 1.0);  // 2 m from the new anchor, nothing driven since
  EXPECT_TRUE(gate.hold(jump));
  EXPECT_EQ(*jump.node, 1);  // nothing scored within reach: the farthest node that is
}

TEST(ProgressGate, OffAtZeroSlackAndOffThePath) {
  const TopoMap map = straightRoute(6);
  ProgressGate off({.slack = 0.0});
  off.setPath(map, {0, 1, 2, 3, 4, 5});
  Localization a = at(0, 1.0), b = at(5, 1.0);
  EXPECT_FALSE(off.hold(a));
  EXPECT_FALSE(off.hold(b));
  ProgressGate gate({.slack = 0.5});
  gate.setPath(map, {0, 1, 2});
  Localization start = at(0, 1.0), elsewhere = at(5, 1.0);
  gate.hold(start);
  EXPECT_FALSE(gate.hold(elsewhere));  // not on the path: the navigator replans from there
}

// Random texture: plenty of ORB corners.
cv::Mat texture(int seed) {
  cv::Mat image(120, 160, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(image, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(image, image, {5, 5}, 1.2);
  return image;
}

TEST(ArrivalCheck, TheSameViewIsReachedAnotherIsNotAndBareViewsAskTheModel) {
  const FeatureMatcher matcher(CameraConfig{});
  ArrivalCheck check(matcher, {});
  int asked = 0;
  auto model = [&] {
    ++asked;
    return 1.0;
  };
  std::string why;
  const cv::Mat goal = texture(1);
  EXPECT_TRUE(check.check(goal.clone(), goal, model, why));
  EXPECT_NE(why.find("shows the goal's image"), std::string::npos) << why;
  ASSERT_TRUE(check.lastView());
  EXPECT_TRUE(check.lastView()->same_place);
  EXPECT_FALSE(check.check(texture(2), goal, model, why));
  EXPECT_NE(why.find("does not show"), std::string::npos) << why;
  EXPECT_EQ(asked, 0);  // textured views: geometry decides, never the model

  const cv::Mat bare(120, 160, CV_8UC3, cv::Scalar(90, 90, 90));
  check.forgetGoal();
  EXPECT_FALSE(check.lastView());
  EXPECT_TRUE(check.check(bare, bare, model, why));  // the model says 1 step, under 3
  EXPECT_EQ(asked, 1);
  EXPECT_NE(why.find("too little texture"), std::string::npos) << why;
  EXPECT_FALSE(check.check(
      bare, bare, [] { return 5.0; }, why));
}

ViewComparison viewWith(int consistent, int matches, double yaw, double scale) {
  ViewComparison v;
  v.consistent = consistent;
  v.matches = matches;
  v.yaw = yaw;
  v.scale = scale;
  v.textured = true;
  return v;
}

TEST(FinalApproach, ServoesTurningFirstThenForwardWhileThePhotoLooksSmaller) {
  FinalApproach approach;
  approach.begin(0.0, 0.0, 0.0);
  const auto turn = approach.propose(0.1, 0.0, viewWith(20, 30, 30 * kDeg, 0.9), std::nullopt);
  ASSERT_FALSE(turn.give_up);
  ASSERT_EQ(turn.waypoints.size(), 5u);
  EXPECT_LT(std::hypot(turn.waypoints.back().x, turn.waypoints.back().y), 0.1);  // in place
  EXPECT_NEAR(std::atan2(turn.waypoints.back().sin_yaw, turn.waypoints.back().cos_yaw), 30 * kDeg,
              1e-9);
  const auto forward = approach.propose(0.1, 0.0, viewWith(20, 30, 2 * kDeg, 0.9), std::nullopt);
  EXPECT_FALSE(forward.give_up);
  EXPECT_NEAR(forward.waypoints.back().x, 1.0, 0.01);
  // Aligned and the scene already as big as in the photo, and still not the same view.
  EXPECT_TRUE(approach.propose(0.1, 0.0, viewWith(20, 30, 2 * kDeg, 1.1), std::nullopt).give_up);
}

TEST(FinalApproach, WhenTheViewBlursItKeepsTurningToWhereItLastSawThePhoto) {
  FinalApproach approach;
  approach.begin(0.0, 0.0, 0.0);
  approach.propose(0.0, 0.5, viewWith(20, 30, 30 * kDeg, 0.9), std::nullopt);  // faces 0.5 + 30 deg
  // Turned 12 degrees; now too few matches agree: 18 degrees to go by odometry, not the photo's
  // turn from its node (unknown here) and not giving up.
  const auto p = approach.propose(0.0, 0.5 + 12 * kDeg, viewWith(3, 40, 0, 1), std::nullopt);
  ASSERT_FALSE(p.give_up);
  ASSERT_FALSE(p.waypoints.empty());
  EXPECT_NEAR(std::atan2(p.waypoints.back().sin_yaw, p.waypoints.back().cos_yaw), 18 * kDeg, 1e-9);
  EXPECT_TRUE(approach.propose(0.0, 0.5 + 29 * kDeg, viewWith(3, 40, 0, 1), std::nullopt).give_up);
}

TEST(WaypointBlend, TurnsByTheBearingAndBlendsPositionsAndHeadings) {
  std::vector<NormalisedWaypoint> gnm = {{1, 0, 1, 0}, {2, 0, 1, 0}};
  WaypointBlend::turn(gnm, 90 * kDeg);
  EXPECT_NEAR(gnm[1].x, 0.0, 1e-12);
  EXPECT_NEAR(gnm[1].y, 2.0, 1e-12);
  EXPECT_NEAR(gnm[1].sin_yaw, 1.0, 1e-12);
  const std::vector<NormalisedWaypoint> taught = {{1, 0, 1, 0}, {2, 0, 1, 0}, {3, 0, 1, 0}};
  WaypointBlend::blend(gnm, taught, 0.5);
  ASSERT_EQ(gnm.size(), 2u);  // as many as both have
  EXPECT_NEAR(gnm[1].x, 1.0, 1e-12);
  EXPECT_NEAR(gnm[1].y, 1.0, 1e-12);
  EXPECT_NEAR(std::atan2(gnm[1].sin_yaw, gnm[1].cos_yaw), 45 * kDeg, 1e-12);
  std::vector<NormalisedWaypoint> same = {{1, 1, 1, 0}};
  WaypointBlend::blend(same, taught, 0.0);
  EXPECT_EQ(same[0].y, 1.0);  // weight 0: the GNM's alone
  const WaypointBlend blend({.bearing_gain = 0.5, .taught_path_weight = 1.0});
  EXPECT_DOUBLE_EQ(blend.turnFor(0.2), 0.1);
  EXPECT_FALSE(blend.wantsBearing(1.0));  // the taught path alone: no bearing to measure
  EXPECT_TRUE(blend.wantsBearing(0.0));
}

TEST(StepLimit, CapsTheSpeedKeepingTheCurvatureAndHalvesItWhileCautious) {
  const StepLimit limit({.max_step = 0.25, .cautious_start = 0.5});
  const VelocityCommand fast{2.0, 0.0, 1.0};
  const VelocityCommand capped = limit.limit(fast, 4.0, false);  // 0.25 m x 4 Hz = 1 m/s
  EXPECT_DOUBLE_EQ(capped.v, 1.0);
  EXPECT_DOUBLE_EQ(capped.w, 0.5);
  EXPECT_DOUBLE_EQ(limit.limit(fast, 4.0, true).v, 0.5);
  const VelocityCommand slow{0.2, 0.0, 0.3};
  EXPECT_DOUBLE_EQ(limit.limit(slow, 4.0, false).w, 0.3);
  EXPECT_TRUE(limit.cautious(false, false, 0.2));   // not yet fixed, under 0.5 m
  EXPECT_FALSE(limit.cautious(false, false, 0.6));  // driven past the cautious start
  EXPECT_FALSE(limit.cautious(false, true, 0.2));   // fixed against the map
  EXPECT_TRUE(limit.cautious(true, true, 5.0));     // approaching
  EXPECT_DOUBLE_EQ(StepLimit({.max_step = 0.0, .max_turn_step = 0.0}).limit(fast, 4.0, true).v,
                   2.0);  // no cap
}

TEST(StepLimit, CapsTheTurnPerPeriodKeepingTheCurvature) {
  const StepLimit limit({.max_step = 0.25, .cautious_start = 0.5, .max_turn_step = 0.35});
  const VelocityCommand spin{0.0, 0.0, 4.0};  // 1 rad a frame at 4 Hz
  EXPECT_DOUBLE_EQ(limit.limit(spin, 4.0, false).w, 1.4);
  const VelocityCommand arc{0.8, 0.0, 2.8};  // within the speed cap, twice the turn cap
  const VelocityCommand out = limit.limit(arc, 4.0, false);
  EXPECT_DOUBLE_EQ(out.w, 1.4);
  EXPECT_DOUBLE_EQ(out.v, 0.4);  // the same curvature, slower
}

TEST(SubgoalSelector, OneAheadAndOneMoreWhenTheModelSaysItIsNear) {
  const SubgoalSelector ours;  // one ahead, advance when near
  std::vector<std::size_t> asked;
  auto far = [&](std::size_t k) {
    asked.push_back(k);
    return 6.0;
  };
  EXPECT_EQ(ours.select(2, 10, 1.0, far).index, 3u);
  EXPECT_EQ(asked, std::vector<std::size_t>({3}));
  asked.clear();
  auto near = [&](std::size_t k) {
    asked.push_back(k);
    return k == 3 ? 1.0 : 4.0;
  };
  const auto choice = ours.select(2, 10, 1.0, near);
  EXPECT_EQ(choice.index, 4u);
  EXPECT_DOUBLE_EQ(choice.distance, 4.0);
  EXPECT_EQ(asked, std::vector<std::size_t>({3, 4}));  // the last answer is the chosen node's
  EXPECT_EQ(ours.select(9, 10, 1.0, near).index, 9u);  // the path's end stays the subgoal
}

TEST(SubgoalSelector, TheAuthorsRuleSteersAtTheEstimateUntilItIsNear) {
  const SubgoalSelector authors({.close_threshold = 3.0, .ahead = 0, .advance_when_near = false});
  auto near = [](std::size_t) { return 1.0; };
  EXPECT_EQ(authors.select(2, 10, 5.0, near).index, 2u);  // the estimate, not yet near
  EXPECT_EQ(authors.select(2, 10, 2.0, near).index, 3u);  // near it: the next
  EXPECT_EQ(authors.select(9, 10, 2.0, near).index, 9u);
}

TEST(StartSearch, TurnsLeftUntilAFullCircleByOdometry) {
  RobotConfig robot;
  robot.max_w = 1.0;
  robot.frame_rate = 4.0;
  StartSearch search;
  EXPECT_TRUE(search.possible(robot));
  search.begin(3.0);
  double yaw = 3.0;
  int steps = 0;
  while (const auto c = search.turn(yaw, robot)) {
    EXPECT_DOUBLE_EQ(c->w, 0.5);
    EXPECT_EQ(c->v, 0.0);
    yaw = std::remainder(yaw + 0.5 / robot.frame_rate, 2 * std::numbers::pi);  // it turned
    ASSERT_LT(++steps, 100);
  }
  EXPECT_FALSE(search.active());
  EXPECT_NEAR(search.turned(), 2 * std::numbers::pi, 0.13);  // across the wrap at pi too
  robot.drive = DriveType::kAckermann;
  EXPECT_FALSE(search.possible(robot));
  EXPECT_FALSE(StartSearch({.max_turn = 0}).possible(RobotConfig{}));
}

TEST(StartSearch, GivesUpWhenOdometryNeverSeesTheTurn) {
  RobotConfig robot;
  robot.max_w = 1.0;
  robot.frame_rate = 4.0;
  StartSearch search;
  search.begin(0.0);
  int steps = 0;
  while (search.turn(0.0, robot)) ASSERT_LT(++steps, 1000);
  // A full turn takes 2 pi / 0.5 rad/s x 4 Hz = 50 steps; twice that at most.
  EXPECT_LE(steps, 101);
  EXPECT_GE(steps, 99);
}

}  // namespace
}  // namespace gnm
