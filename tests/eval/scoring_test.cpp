#include "eval/scoring.h"

#include <gtest/gtest.h>

namespace gnm::eval {
namespace {

Polyline straight(double length, double step = 0.5) {
  Polyline p;
  for (double x = 0; x <= length + 1e-9; x += step) p.emplace_back(x, 0.0);
  return p;
}

TEST(Scoring, PolylineLength) {
  EXPECT_DOUBLE_EQ(polylineLength({}), 0.0);
  EXPECT_DOUBLE_EQ(polylineLength({{0, 0}, {3, 4}, {3, 0}}), 9.0);
}

TEST(Scoring, ProgressOfAWholeRouteIsOne) {
  EXPECT_NEAR(routeProgress(straight(10), straight(10, 0.1)), 1.0, 1e-9);
}

TEST(Scoring, ProgressOfHalfARoute) {
  EXPECT_NEAR(routeProgress(straight(10), straight(5, 0.1)), 0.5, 0.01);
}

TEST(Scoring, ProgressCountsTheFarthestPointNotTheLast) {
  Polyline t = straight(6, 0.1);
  for (double x = 6; x >= 2; x -= 0.1) t.emplace_back(x, 0.0);
  EXPECT_NEAR(routeProgress(straight(10), t), 0.6, 0.01);
}

TEST(Scoring, ProgressIgnoresPointsOutsideTheCorridor) {
  // Driving parallel to the route 3 m away covers none of it.
  Polyline t;
  for (double x = 0; x <= 10; x += 0.1) t.emplace_back(x, 3.0);
  EXPECT_DOUBLE_EQ(routeProgress(straight(10), t), 0.0);
  // 0.5 m off to the side still follows it.
  Polyline near;
  for (double x = 0; x <= 8; x += 0.1) near.emplace_back(x, 0.5);
  EXPECT_NEAR(routeProgress(straight(10), near), 0.8, 0.01);
}

TEST(Scoring, ProgressDoesNotSkipAcrossARouteThatDoublesBack) {
  // A hairpin: out along y = 0, back along y = 0.8. Standing at the start is next to the
  // route's end, but that is no progress.
  Polyline route = straight(5, 0.1);
  for (double x = 5; x >= 0; x -= 0.1) route.emplace_back(x, 0.8);
  const Polyline at_start{{0, 0}, {0.05, 0}, {0.1, 0}};
  EXPECT_LT(routeProgress(route, at_start), 0.05);
  // Going out to the turn and half way back is 75 %.
  Polyline t = straight(5, 0.1);
  for (double x = 5; x >= 2.5; x -= 0.1) t.emplace_back(x, 0.8);
  EXPECT_NEAR(routeProgress(route, t), 0.75, 0.03);
}

TEST(Scoring, PathLengthRatio) {
  EXPECT_NEAR(pathLengthRatio(straight(10), straight(10)), 1.0, 1e-9);
  // A detour: 10 m route, driven as 5 + 5 + lateral 2 + 2.
  const Polyline detour{{0, 0}, {5, 0}, {5, 2}, {10, 2}, {10, 0}};
  EXPECT_NEAR(pathLengthRatio(straight(10), detour), 1.4, 1e-9);
  EXPECT_DOUBLE_EQ(pathLengthRatio({}, detour), 0.0);
}

}  // namespace
}  // namespace gnm::eval
