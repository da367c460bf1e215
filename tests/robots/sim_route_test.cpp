// Routes: collision-free for the robot's disc, through the only gap, reproducible by seed.
#include <gtest/gtest.h>

#include "core/errors.h"
#include "robots/sim/route_planner.h"
#include "tests/robots/sim_test_worlds.h"

namespace gnm::sim {
namespace {

// A room [-3, 3]^2 split by a wall at x in [0, 0.2) with a 1 m gap at y in [1.5, 2.5).
World gapWorld(bool gap = true) {
  World w = test::boxWorld({0, -3, 0, 0.2, 3, 1.0}, test::kWallRed, -3, -3, 3, 3, 1.2);
  VoxelGrid g = w.solid();
  if (gap)
    for (int k = 0; k < 20; ++k)
      for (int j = 30; j < 50; ++j)
        for (int i = 0; i < 4; ++i) g.set(i, j, k, kEmpty);
  std::vector<std::uint32_t> ground(static_cast<std::size_t>(g.size().x()) * g.size().y(), kEmpty);
  return World(std::move(g), std::move(ground), "gap");
}

TEST(RoutePlanner, GoesThroughTheGapWithClearance) {
  const World w = gapWorld();
  const RobotConfig robot = test::testRobot();  // radius 0.2
  const RoutePlanner p(w, robot);
  RouteRequest req;
  req.from = Eigen::Vector2d(-2, -2);
  req.to = Eigen::Vector2d(2, -2);
  req.iterations = 1500;
  const Route r = p.plan(req);
  ASSERT_GE(r.waypoints.size(), 10u);
  EXPECT_TRUE(r.waypoints.front().isApprox(*req.from, 1e-9));
  EXPECT_LT((r.waypoints.back() - *req.to).norm(), 0.06);
  bool through_gap = false;
  for (std::size_t n = 0; n < r.waypoints.size(); ++n) {
    const auto& q = r.waypoints[n];
    EXPECT_GE(p.map().clearance(q.x(), q.y()), robot.geometry.radius) << n;
    if (q.x() > -0.1 && q.x() < 0.3) through_gap |= q.y() > 1.5 && q.y() < 2.5;
    if (n > 0) {
      EXPECT_LT((q - r.waypoints[n - 1]).norm(), 0.2 + 1e-6) << "evenly spaced";
    }
  }
  EXPECT_TRUE(through_gap);
  EXPECT_GE(r.min_clearance, 0.0);
  EXPECT_GT(r.length, 8.0) << "around through the gap, not across the wall";
  // Same request, same route.
  const Route again = p.plan(req);
  ASSERT_EQ(again.waypoints.size(), r.waypoints.size());
  for (std::size_t n = 0; n < r.waypoints.size(); ++n)
    EXPECT_TRUE(again.waypoints[n].isApprox(r.waypoints[n], 0));
}

TEST(RoutePlanner, ByLengthAndSeed) {
  const World w = gapWorld();
  const RoutePlanner p(w, test::testRobot());
  RouteRequest req;
  req.length = 4.0;
  req.seed = 3;
  req.iterations = 800;
  const Route r = p.plan(req);
  EXPECT_NEAR(r.grid_length, 4.0, 0.6);
  EXPECT_GT(r.length, 2.5);
  EXPECT_LT(r.length, 5.0);
}

TEST(RoutePlanner, BadEndsAndNoRoute) {
  const RoutePlanner p(gapWorld(), test::testRobot());
  RouteRequest req;
  req.from = Eigen::Vector2d(0.1, -2);  // in the wall
  req.to = Eigen::Vector2d(2, -2);
  EXPECT_THROW(p.plan(req), InputError);
  req.from = Eigen::Vector2d(-20, 0);  // outside
  EXPECT_THROW(p.plan(req), InputError);
  const RoutePlanner closed(gapWorld(false), test::testRobot());
  req.from = Eigen::Vector2d(-2, -2);
  try {
    closed.plan(req);
    FAIL();
  } catch (const InputError&) {
    FAIL() << "not bad input: there is just no way through";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not connected"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gnm::sim
