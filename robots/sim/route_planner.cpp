#include "robots/sim/route_planner.h"

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/errors.h"
#include "robots/sim/rng.h"

namespace gnm::sim {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

std::uint_fast32_t ompl_seed(std::uint64_t seed, std::uint64_t salt) {
  return static_cast<std::uint_fast32_t>((mix64(seed ^ salt) & 0x7fffffffu) | 1u);
}

// OMPL's samplers, planners and simplifier draw from RNGs seeded from a process-wide sequence;
// these give each of ours a seed of its own so that a route depends on the request only.
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint64_t seed) : RealVectorStateSampler(space) {
    rng_.setLocalSeed(ompl_seed(seed, 1));
  }
};
class SeededRRTstar : public og::RRTstar {
 public:
  SeededRRTstar(const ob::SpaceInformationPtr& si, std::uint64_t seed) : RRTstar(si) {
    rng_.setLocalSeed(ompl_seed(seed, 2));
  }
};
class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, std::uint64_t seed) : PathSimplifier(si) {
    rng_.setLocalSeed(ompl_seed(seed, 3));
  }
};

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}
std::string pt(const Eigen::Vector2d& p) { return "(" + fmt(p.x()) + ", " + fmt(p.y()) + ")"; }

}  // namespace

RoutePlanner::RoutePlanner(const World& world, const RobotConfig& robot)
    : world_name_(world.name()),
      bounds_(world.bounds()),
      radius_(robot.geometry.radius),
      map_(world, bodyBand(robot)) {}

Route RoutePlanner::plan(const RouteRequest& req) const {
  const double need = radius_ + req.margin;
  if (req.from.has_value() != req.to.has_value())
    throw InputError("route: give both --from and --to, or neither (then --length)");
  if (!(req.spacing > 0)) throw InputError("route: --spacing must be > 0");
  if (req.iterations < 1) throw InputError("route: --iterations must be >= 1");
  Eigen::Vector2d from, to;
  double grid_length = 0;
  if (req.from) {
    for (const auto& [name, p] : {std::pair{"--from", *req.from}, std::pair{"--to", *req.to}}) {
      if (!map_.inside(p.x(), p.y()))
        throw InputError(std::string("route ") + name + " " + pt(p) + " is outside world '" +
                         world_name_ + "'");
      const double c = map_.clearance(p.x(), p.y());
      if (c < need)
        throw InputError(std::string("route ") + name + " " + pt(p) +
                         " is too close to an obstacle: clearance " + fmt(c) +
                         " m, the robot needs " + fmt(need) + " m (radius " + fmt(radius_) +
                         " + margin " + fmt(req.margin) + ")");
    }
    from = *req.from;
    to = *req.to;
    const cv::Mat geo = map_.geodesicFrom(map_.cellOf(from.x(), from.y()), need);
    const Eigen::Vector2i gc = map_.cellOf(to.x(), to.y());
    grid_length = geo.at<float>(gc.y(), gc.x());
    if (grid_length < 0)
      throw std::runtime_error("no route from " + pt(from) + " to " + pt(to) + " in world '" +
                               world_name_ + "': they are not connected for a robot of radius " +
                               fmt(radius_) + " m");
  } else {
    if (!(req.length > 0)) throw InputError("route: --length must be > 0");
    Rng rng(mix64(req.seed ^ 0x60a1ULL));
    double best_err = 1e300;
    for (int attempt = 0; attempt < 12 && best_err > 0.15 * req.length; ++attempt) {
      Eigen::Vector2i s(-1, -1);
      for (int n = 0; n < 500; ++n) {
        const Eigen::Vector2i c(rng.range(0, map_.width() - 1), rng.range(0, map_.height() - 1));
        const Eigen::Vector2d p = map_.centreOf(c);
        if (map_.clearance(p.x(), p.y()) >= need + 0.1) {
          s = c;
          break;
        }
      }
      if (s.x() < 0) break;
      const cv::Mat geo = map_.geodesicFrom(s, need);
      // Goals whose grid distance is within 15% of the length; else the closest to it.
      std::vector<Eigen::Vector2i> near;
      Eigen::Vector2i closest(-1, -1);
      double closest_err = 1e300;
      for (int cy = 0; cy < map_.height(); ++cy)
        for (int cx = 0; cx < map_.width(); ++cx) {
          const float d = geo.at<float>(cy, cx);
          if (d <= 0) continue;
          const Eigen::Vector2d p = map_.centreOf({cx, cy});
          if (map_.clearance(p.x(), p.y()) < need + 0.05) continue;
          const double err = std::abs(d - req.length);
          if (err <= 0.15 * req.length) near.push_back({cx, cy});
          if (err < closest_err) {
            closest_err = err;
            closest = {cx, cy};
          }
        }
      const Eigen::Vector2i g =
          near.empty() ? closest : near[rng.range(0, static_cast<int>(near.size()) - 1)];
      if (g.x() < 0) continue;
      const double err = near.empty() ? closest_err : 0.0;
      if (err < best_err) {
        best_err = err;
        from = map_.centreOf(s);
        to = map_.centreOf(g);
        grid_length = geo.at<float>(g.y(), g.x());
      }
    }
    if (best_err > 1e299)
      throw std::runtime_error("no route: world '" + world_name_ +
                               "' has no free space for a robot of radius " + fmt(radius_) + " m");
    if (best_err > 0.15 * req.length)
      spdlog::warn("route: no route of about {} m in world '{}'; the closest found is {:.1f} m",
                   req.length, world_name_, grid_length);
  }

  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  const WorldBounds& b = bounds_;
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, b.min_x);
  bounds.setHigh(0, b.max_x);
  bounds.setLow(1, b.min_y);
  bounds.setHigh(1, b.max_y);
  space->setBounds(bounds);
  const std::uint64_t seed = req.seed;
  space->setStateSamplerAllocator(
      [seed](const ob::StateSpace* s) { return std::make_shared<SeededSampler>(s, seed); });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  const OccupancyMap& map = map_;
  si->setStateValidityChecker([&map, need](const ob::State* s) {
    const auto* r = s->as<ob::RealVectorStateSpace::StateType>();
    return map.clearance(r->values[0], r->values[1]) >= need;
  });
  si->setStateValidityCheckingResolution(0.5 * map_.resolution() / space->getMaximumExtent());
  si->setup();
  ob::ScopedState<ob::RealVectorStateSpace> start(space), goal(space);
  start[0] = from.x();
  start[1] = from.y();
  goal[0] = to.x();
  goal[1] = to.y();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(start, goal, map_.resolution());
  pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
  auto planner = std::make_shared<SeededRRTstar>(si, seed);
  planner->setRange(std::min(3.0, 0.25 * space->getMaximumExtent()));
  planner->setProblemDefinition(pdef);
  planner->setup();
  int used = 0;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(req.time_limit);
  const int budget = req.iterations;
  const ob::PlannerTerminationCondition ptc([&used, budget, deadline] {
    return ++used > budget || std::chrono::steady_clock::now() > deadline;
  });
  planner->solve(ptc);
  if (!pdef->hasExactSolution())
    throw std::runtime_error("no route found from " + pt(from) + " to " + pt(to) + " in " +
                             std::to_string(std::min(used, budget)) +
                             " RRT* iterations (try --iterations " + std::to_string(budget * 4) +
                             ")");
  og::PathGeometric path = *pdef->getSolutionPath()->as<og::PathGeometric>();
  SeededSimplifier simplifier(si, seed);
  simplifier.reduceVertices(path);
  simplifier.shortcutPath(path);
  simplifier.smoothBSpline(path, 4);
  // Resample at an even spacing along the smoothed path (the last gap may be shorter).
  std::vector<Eigen::Vector2d> poly;
  for (std::size_t n = 0; n < path.getStateCount(); ++n) {
    const auto* r = path.getState(n)->as<ob::RealVectorStateSpace::StateType>();
    poly.emplace_back(r->values[0], r->values[1]);
  }
  Route route;
  route.iterations = std::min(used, budget);
  route.grid_length = grid_length;
  route.min_clearance = 1e300;
  route.waypoints.push_back(poly.front());
  double carried = 0;  // metres walked since the last waypoint
  for (std::size_t n = 1; n < poly.size(); ++n) {
    const Eigen::Vector2d a = poly[n - 1], seg = poly[n] - poly[n - 1];
    const double len = seg.norm();
    double s = req.spacing - carried;
    while (s <= len) {
      route.waypoints.push_back(a + seg * (s / len));
      s += req.spacing;
    }
    carried = len - (s - req.spacing);
  }
  if ((route.waypoints.back() - poly.back()).norm() > 1e-9) route.waypoints.push_back(poly.back());
  for (const auto& q : route.waypoints)
    route.min_clearance = std::min(route.min_clearance, map_.clearance(q.x(), q.y()) - radius_);
  // The guarantee: the robot's disc is free at every waypoint and along every segment between
  // them (sampled at half a cell). The margin is the planner's buffer, not part of it.
  for (std::size_t n = 1; n < route.waypoints.size(); ++n) {
    const Eigen::Vector2d a = route.waypoints[n - 1], c = route.waypoints[n];
    const double len = (c - a).norm();
    route.length += len;
    const int steps = std::max(1, static_cast<int>(std::ceil(len / (0.5 * map_.resolution()))));
    for (int s = 0; s <= steps; ++s) {
      const Eigen::Vector2d q = a + (c - a) * (static_cast<double>(s) / steps);
      const double clear = map_.clearance(q.x(), q.y()) - radius_;
      route.min_clearance = std::min(route.min_clearance, clear);
      if (clear < 0)
        throw std::runtime_error("the smoothed route touches an obstacle near " + pt(q) +
                                 " (try another --seed or more --iterations)");
    }
  }
  const Eigen::Vector2d d =
      route.waypoints.size() > 1 ? route.waypoints[1] - route.waypoints[0] : Eigen::Vector2d(1, 0);
  route.start = Pose2(route.waypoints[0].x(), route.waypoints[0].y(), std::atan2(d.y(), d.x()));
  return route;
}

}  // namespace gnm::sim
