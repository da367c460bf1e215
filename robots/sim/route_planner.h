#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/pose.h"
#include "robots/robot_config.h"
#include "robots/sim/occupancy_map.h"
#include "robots/sim/world.h"

namespace gnm::sim {

struct RouteRequest {
  // Both or neither. Without them, a start and goal are drawn from `seed` with a shortest
  // free path of about `length` metres between them.
  std::optional<Eigen::Vector2d> from, to;
  double length = 10.0;
  std::uint64_t seed = 1;
  int iterations = 3000;     // RRT* iterations: the budget that makes a route reproducible
  double time_limit = 10.0;  // seconds, a cap on top of the iterations
  double spacing = 0.2;      // metres between the waypoints written out
  double margin = 0.05;      // clearance kept beyond the robot's radius (m)
};

struct Route {
  std::vector<Eigen::Vector2d> waypoints;
  Pose2 start;               // the first waypoint, facing along the route
  double length = 0;         // metres along the waypoints
  double grid_length = 0;    // the shortest 8-connected grid path between the ends (m)
  double min_clearance = 0;  // smallest clearance of the robot's edge along the route (m)
  int iterations = 0;        // RRT* iterations used
};

// Collision-free, smooth routes for a robot's disc through a world: OMPL's RRT* (path-length
// objective) in R^2 over the world's occupancy for the robot's body band, inflated by its
// radius plus a margin, then OMPL's shortcutting and B-spline smoothing, resampled to an even
// spacing. This is the scripted teleoperator's planner: it sees the world's ground truth, and
// only tools that stand in for a human may use it (never the navigator).
class RoutePlanner {
 public:
  // Keeps what it needs of the world (its occupancy for the robot), not the world itself.
  RoutePlanner(const World& world, const RobotConfig& robot);

  // InputError for endpoints outside the world or in obstacles; std::runtime_error when there
  // is no route (the ends are not connected, or the budget ran out).
  Route plan(const RouteRequest& request) const;
  const OccupancyMap& map() const { return map_; }

 private:
  std::string world_name_;
  WorldBounds bounds_;
  double radius_;
  OccupancyMap map_;
};

}  // namespace gnm::sim
