#pragma once

#include <Eigen/Core>
#include <vector>

namespace gnm::eval {

using Polyline = std::vector<Eigen::Vector2d>;

// Metres along the points, in order.
double polylineLength(const Polyline& points);

// How far along `route` (the teach traversal's true positions, start to goal) the robot's true
// `trajectory` got, as a fraction of the route's length in [0, 1]: the paper's "progress made
// towards the goal". Each trajectory point is matched to the nearest route point within a window
// around the last match (from `back` metres behind it to the distance driven since then plus
// `corridor` ahead), so a route that doubles back on itself is not skipped through; points
// farther than `corridor` from the route leave the match where it was. The score is the
// farthest match.
double routeProgress(const Polyline& route, const Polyline& trajectory, double corridor = 1.0,
                     double back = 1.0);

// The robot's path length over the route's (a detour scores > 1); 0 for a route of no length.
double pathLengthRatio(const Polyline& route, const Polyline& trajectory);

}  // namespace gnm::eval
