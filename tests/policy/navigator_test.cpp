// The navigator's loop on test doubles (a fake robot walking a line of fake places, a fake model):
// it localises, plans, advances subgoals, reaches node and image goals, and stops the robot.
// Nothing here depends on a trained model.
#include "policy/navigator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "mapping/node_embeddings.h"
#include "policy/navigator_run.h"
#include "robots/controllers/authors_controller.h"
#include "tests/mapping/map_fixtures.h"
#include "tests/policy/fake_robot.h"

namespace gnm::test {
namespace {

struct Scene {
  explicit Scene(std::vector<Place> robot_places = eastward(0, 0, 12),
                 RobotConfig cfg = testRobot())
      : robot(cfg, std::move(robot_places)), controller(2) {
    ids = fake.addTraversal(eastward(0, 0, 12));
    embeddings = std::make_unique<NodeEmbeddings>(model, fake.map, fake.images);
    nav = std::make_unique<Navigator>(fake.map, fake.images, model, *embeddings, controller,
                                      robot.config());
  }
  FakeMap fake;
  std::vector<NodeId> ids;
  FakeNavigatorModel model;
  FakeRobot robot;
  AuthorsController controller;
  std::unique_ptr<NodeEmbeddings> embeddings;
  std::unique_ptr<Navigator> nav;
};

TEST(Navigator, WaitsForAFullContext) {
  Scene s;
  s.nav->setGoal(s.ids.back());
  auto f = s.robot.nextFrame(1);
  EXPECT_FALSE(s.nav->step(*f).ready);
  f = s.robot.nextFrame(1);
  EXPECT_FALSE(s.nav->step(*f).ready);
  f = s.robot.nextFrame(1);
  EXPECT_TRUE(s.nav->step(*f).ready);
}

TEST(Navigator, LocalisesPlansAndAdvancesTheSubgoal) {
  Scene s;
  s.nav->setGoal(s.ids.back());
  NavigatorStep st;
  for (int i = 0; i < 3; ++i) st = s.nav->step(*s.robot.nextFrame(1));
  ASSERT_TRUE(st.ready);
  ASSERT_TRUE(st.localization.node);
  EXPECT_EQ(*st.localization.node, s.ids[0]);
  EXPECT_TRUE(st.replanned);
  EXPECT_EQ(s.nav->path().front(), s.ids[0]);
  EXPECT_EQ(s.nav->path().back(), s.ids.back());
  EXPECT_EQ(st.remaining, 11u);
  // At node 0 (distance 0 < close threshold) the subgoal is the next node; that one is 1 step
  // away (< close threshold too), so the navigator passes it for node 2.
  ASSERT_TRUE(st.subgoal);
  EXPECT_EQ(*st.subgoal, s.ids[2]);
  EXPECT_FLOAT_EQ(st.subgoal_distance, 2.0f);
  EXPECT_GT(st.command.v, 0.0);
  EXPECT_FALSE(st.reached);
}

TEST(Navigator, ReachesAGoalNodeAndStops) {
  Scene s;
  s.nav->setGoal(s.ids[8]);
  NavigationRunOptions o;
  o.safety.time_limit = 60;
  const NavigationResult r = runNavigation(s.robot, *s.nav, o, nullptr);
  EXPECT_EQ(r.outcome, RunOutcome::kReached) << r.reason;
  EXPECT_EQ(s.robot.calls.back(), 's');
  EXPECT_GE(s.robot.position, 6u);  // within the goal threshold (3 steps) of place 8
  EXPECT_LE(s.robot.position, 8u);
}

TEST(Navigator, ReachesAGoalImage) {
  Scene s;
  const GoalVouch m = s.nav->setGoalImage(placeImage({7, 0, 0}));
  EXPECT_EQ(m.node, s.ids[7]);
  EXPECT_EQ(s.nav->goal(), s.ids[7]);
  NavigationRunOptions o;
  o.safety.time_limit = 60;
  const NavigationResult r = runNavigation(s.robot, *s.nav, o, nullptr);
  EXPECT_EQ(r.outcome, RunOutcome::kReached) << r.reason;
  EXPECT_GE(s.robot.position, 5u);
}

TEST(Navigator, ATaughtPathEndsTheRunOnlyWhereTheFrameShowsTheGoal) {
  // A model blind to this camera scores every node weakly (the right one too), and these tiny
  // images give no fix and no feature match: driving the taught path to its end is dead
  // reckoning from a guess, which must not be called arriving. The final approach on the goal's
  // image cannot see it either, so the robot stops and says so.
  Scene blind;
  blind.model.inner.noise = 12.0f;  // above weak_localisation_above, under relocalise_above
  blind.nav->setGoal(blind.ids[8]);
  NavigationRunOptions o;
  o.safety.time_limit = 30;
  std::vector<RunLogEvent> events;
  o.on_event = [&](const RunLogEvent& e) { events.push_back(e); };
  const NavigationResult r = runNavigation(blind.robot, *blind.nav, o, nullptr);
  EXPECT_EQ(r.outcome, RunOutcome::kNotConfirmed) << r.reason;
  EXPECT_NE(r.reason.find("did not bring the goal's image into view"), std::string::npos)
      << r.reason;
  EXPECT_EQ(blind.robot.calls.back(), 's');
  EXPECT_TRUE(std::any_of(events.begin(), events.end(), [](const RunLogEvent& e) {
    return e.message.find("near the goal by the map, not reached") != std::string::npos;
  }));
  // The same map and run with a model that places the robot confidently: reached.
  Scene sighted;
  sighted.nav->setGoal(sighted.ids[8]);
  EXPECT_EQ(runNavigation(sighted.robot, *sighted.nav, o, nullptr).outcome, RunOutcome::kReached);
}

TEST(Navigator, StartsAtHalfTheStepCapUntilAFixOrHalfAMetre) {
  // These images give no fix, so the first half metre is driven at half max_step a period.
  Scene s;
  NavigatorOptions o;
  o.max_step = 0.04;  // m a period: 0.16 m/s at 4 Hz, under the robot's 0.2 m/s
  Navigator nav(s.fake.map, s.fake.images, s.model, *s.embeddings, s.controller, s.robot.config(),
                o);
  nav.setGoal(s.ids.back());
  NavigatorStep st;
  for (int i = 0; i < 3; ++i) st = nav.step(*s.robot.nextFrame(1));
  ASSERT_TRUE(st.ready);
  EXPECT_GT(st.command.v, 0.0);
  EXPECT_LE(st.command.v, 0.5 * o.max_step * s.robot.config().frame_rate + 1e-9);
  s.robot.command(st.command);
  st = nav.step(*s.robot.nextFrame(1));  // the fake robot moved a whole metre
  EXPECT_GT(st.command.v, 0.5 * o.max_step * s.robot.config().frame_rate + 1e-9);
  EXPECT_LE(st.command.v, o.max_step * s.robot.config().frame_rate + 1e-9);
  o.cautious_start = -1;
  EXPECT_THROW(Navigator(s.fake.map, s.fake.images, s.model, *s.embeddings, s.controller,
                         s.robot.config(), o),
               std::invalid_argument);
}

TEST(Navigator, UnknownGoalNodeIsAnInputError) {
  Scene s;
  EXPECT_THROW(s.nav->setGoal(999), InputError);
}

TEST(Navigator, NoPathToTheGoalHoldsStill) {
  Scene s;
  // A node the chain cannot reach: a second traversal with no edge into it.
  const auto other = s.fake.addTraversal({{30, 30, 1}});
  Planner check(s.fake.map);
  ASSERT_FALSE(check.plan(s.ids[0], other[0]));
  auto nav = std::make_unique<Navigator>(s.fake.map, s.fake.images, s.model, *s.embeddings,
                                         s.controller, s.robot.config());
  nav->setGoal(other[0]);
  NavigatorStep st;
  for (int i = 0; i < 3; ++i) st = nav->step(*s.robot.nextFrame(1));
  EXPECT_TRUE(st.no_path);
  EXPECT_EQ(st.command.v, 0.0);
}

// A photo of a place the map never went is predicted far from every node: refused before the
// robot moves, naming the nearest node, not matched to it and driven to.
TEST(Navigator, AGoalImageOfNoMappedPlaceIsRefused) {
  Scene s;
  try {
    s.nav->setGoalImage(placeImage({40, 40, 1}));
    FAIL() << "an absent goal was accepted";
  } catch (const GoalRefused& e) {
    EXPECT_NE(std::string(e.what()).find("matches no place in the map"), std::string::npos)
        << e.what();
  }
  // The authors' recipe has no such check.
  Navigator authors(s.fake.map, s.fake.images, s.model, *s.embeddings, s.controller,
                    s.robot.config(), NavigatorOptions::authors());
  EXPECT_NO_THROW(authors.setGoalImage(placeImage({40, 40, 1})));
}

}  // namespace
}  // namespace gnm::test
