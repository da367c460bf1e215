// Perturbed states off a route: contexts along the motion that led there, the goal ahead on the
// route, stopped robots, seeds, bad options.
#include "dataset/perturbed_states.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/errors.h"
#include "tests/robots/sim_test_worlds.h"

namespace gnm {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

// An open 12 m room with one box in it, and the small test robot (32x24 camera).
const sim::World& room() {
  static const sim::World w =
      sim::test::boxWorld({1, 1, 0, 1.6, 1.6, 1.0}, sim::test::kWallRed, -6, -6, 6, 6, 2.0, true);
  return w;
}

PerturbedStateOptions options(std::vector<Perturbation> p, std::uint64_t seed = 1) {
  PerturbedStateOptions o;
  o.bases = 3;
  o.bases_per_route = 3;
  o.context_frames = 4;
  o.goal_steps = 5;
  o.route_length = 5;
  o.perturbations = std::move(p);
  o.seed = seed;
  o.render_threads = 1;
  return o;
}

TEST(PerturbedStates, ContextsKeepTheRoutesMotionAndEndAtThePerturbedPose) {
  const RobotConfig robot = sim::test::testRobot();
  const PerturbedStateSampler s(room(), robot,
                                options({{PerturbationKind::kHeading, 0},
                                         {PerturbationKind::kHeading, 45},
                                         {PerturbationKind::kLateral, -0.3}}));
  EXPECT_DOUBLE_EQ(s.step(), kSpeedFraction * robot.max_v / robot.frame_rate);
  const auto bases = s.sample();
  ASSERT_EQ(bases.size(), 3u);
  for (const ProbeBase& b : bases) {
    ASSERT_EQ(b.states.size() + b.skipped, 3u);
    ASSERT_EQ(b.skipped, 0) << "an open room leaves every context clear";
    const PerturbedState& on = b.states[0];
    const PerturbedState& turned = b.states[1];
    const PerturbedState& shifted = b.states[2];
    EXPECT_TRUE(on.context_poses.back().isApprox(b.pose, 1e-9));
    EXPECT_TRUE(turned.context_poses.back().isApprox(b.pose * Pose2(0, 0, 45 * kDeg), 1e-9));
    EXPECT_TRUE(shifted.context_poses.back().isApprox(b.pose * Pose2(0, -0.3, 0), 1e-9));
    ASSERT_EQ(on.context.size(), 4u);
    EXPECT_EQ(on.context[0].cols, robot.camera.width);
    for (std::size_t i = 1; i < on.context_poses.size(); ++i) {
      // The same drive, moved: each step of a perturbed context is the route's own step.
      const Pose2 step = on.context_poses[i - 1].relative(on.context_poses[i]);
      EXPECT_TRUE(
          turned.context_poses[i - 1].relative(turned.context_poses[i]).isApprox(step, 1e-9));
      EXPECT_TRUE(
          shifted.context_poses[i - 1].relative(shifted.context_poses[i]).isApprox(step, 1e-9));
      EXPECT_NEAR(step.translation().norm(), s.step(), 0.02);
    }
    // The goal is five steps ahead on the route; a robot turned 45 degrees left must turn back
    // right by as much, and one shifted right must head left.
    EXPECT_NEAR(on.goal_distance, 5 * s.step(), 0.03);
    EXPECT_NEAR(turned.goal_bearing, on.goal_bearing - 45 * kDeg, 1e-9);
    EXPECT_GT(shifted.goal_bearing, 20 * kDeg);
    EXPECT_FALSE(b.goal.empty());
  }
}

TEST(PerturbedStates, AStoppedRobotSeesOneFrameAndTheSeedDecides) {
  const RobotConfig robot = sim::test::testRobot();
  const auto a =
      PerturbedStateSampler(room(), robot, options({{PerturbationKind::kStopped, -30}}, 5))
          .sample();
  const auto b =
      PerturbedStateSampler(room(), robot, options({{PerturbationKind::kStopped, -30}}, 5))
          .sample();
  const auto c =
      PerturbedStateSampler(room(), robot, options({{PerturbationKind::kStopped, -30}}, 6))
          .sample();
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a[0].states.empty());
  const PerturbedState& st = a[0].states[0];
  for (const Pose2& p : st.context_poses)
    EXPECT_TRUE(p.isApprox(a[0].pose * Pose2(0, 0, -30 * kDeg)));
  EXPECT_EQ(cv::norm(st.context.front(), st.context.back(), cv::NORM_INF), 0.0);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(a[i].pose.isApprox(b[i].pose));
  EXPECT_FALSE(a[0].pose.isApprox(c[0].pose, 1e-3)) << "another seed, other places";
}

TEST(PerturbedStates, BadOptionsAreInputErrors) {
  const RobotConfig robot = sim::test::testRobot();
  auto make = [&](PerturbedStateOptions o) { PerturbedStateSampler s(room(), robot, o); };
  EXPECT_THROW(make(options({})), InputError);
  EXPECT_THROW(make(options({{PerturbationKind::kLateral, 2.5}})), InputError);
  EXPECT_THROW(make(options({{PerturbationKind::kHeading, 200}})), InputError);
  EXPECT_THROW(make(options({{PerturbationKind::kHeading, std::nan("")}})), InputError);
  auto o = options({{PerturbationKind::kHeading, 0}});
  o.goal_steps = 0;
  EXPECT_THROW(make(o), InputError);
  RobotConfig wide = robot;
  wide.geometry.radius = 7;  // wider than the room: no route anywhere
  EXPECT_THROW(
      PerturbedStateSampler(room(), wide, options({{PerturbationKind::kHeading, 0}})).sample(),
      InputError);
}

TEST(PerturbedStates, AContextMovesRigidlyOntoThePerturbedStateOrStandsStill) {
  const std::vector<Pose2> past = {{0, 0, 0}, {0.1, 0, 0}, {0.2, 0, 0}};
  const Pose2 offset(0, 0.5, 30 * kDeg);
  const auto moved = perturbedContext(past, offset, false);
  ASSERT_EQ(moved.size(), past.size());
  EXPECT_NEAR(moved.back().x(), 0.2, 1e-9);
  EXPECT_NEAR(moved.back().y(), 0.5, 1e-9);
  EXPECT_NEAR(moved.back().yaw(), 30 * kDeg, 1e-9);
  for (std::size_t i = 1; i < moved.size(); ++i) {  // the same motion: 0.1 m a step, straight
    EXPECT_NEAR(moved[i - 1].distanceTo(moved[i]), 0.1, 1e-9);
    const Eigen::Vector2d step = moved[i].translation() - moved[i - 1].translation();
    EXPECT_NEAR(std::atan2(step.y(), step.x()), 30 * kDeg, 1e-9);
  }
  const auto still = perturbedContext(past, offset, true);
  for (const Pose2& q : still) EXPECT_NEAR(q.distanceTo(moved.back()), 0, 1e-9);
  EXPECT_TRUE(perturbedContext({}, offset, false).empty());
}

TEST(PerturbedStates, ARouteCurveContinuesFromAnyArcLength) {
  const RouteCurve curve({{0, 0}, {2, 0}, {2, 3}});
  EXPECT_NEAR(curve.length(), 5, 1e-12);
  const auto rest = curve.from(1.0);
  ASSERT_EQ(rest.size(), 3u);
  EXPECT_NEAR((rest[0] - Eigen::Vector2d(1, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((rest[2] - Eigen::Vector2d(2, 3)).norm(), 0, 1e-12);
  EXPECT_NEAR(curve.poseAt(3.0).yaw(), std::numbers::pi / 2, 1e-9);
  EXPECT_EQ(curve.from(5.0).size(), 2u);  // at the end: still a path of two points
}

}  // namespace
}  // namespace gnm
