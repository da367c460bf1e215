#include "dataset/branch_starts.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>

#include "robots/controllers/make_controller.h"
#include "robots/sim/occupancy_map.h"
#include "robots/sim/renderer.h"
#include "robots/sim/route_planner.h"
#include "robots/sim/sim_robot.h"
#include "robots/sim/world.h"

namespace gnm {
namespace {

constexpr int kRecoveryDraws = 12;        // perturbations tried per branch before giving up
constexpr double kArcSearchStep = 0.05;   // m between the route points a position is compared to
constexpr double kArcSearchWindow = 3.0;  // m either side of the last place searched
constexpr double kEndTolerance = 0.3;     // m before the route's end at which a drive is done
constexpr double kRejoinAhead = 2.0;      // m further on where a planned way back meets the route
constexpr double kLineCheckStep = 0.05;   // m between the points a straight way back is checked at

// The arc length of the route point nearest p, searched within a window around `near` (so that
// a route passing close to itself does not make the place jump).
double nearestArc(const RouteCurve& route, const Eigen::Vector2d& p, double near) {
  double best_s = near, best_d = 1e300;
  const double from = std::max(0.0, near - kArcSearchWindow);
  const double to = std::min(route.length(), near + kArcSearchWindow);
  for (double s = from; s <= to + 1e-9; s += kArcSearchStep) {
    const double d = (route.at(s) - p).squaredNorm();
    if (d < best_d) best_d = d, best_s = s;
  }
  return best_s;
}

bool lineFree(const sim::OccupancyMap& map, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
              double radius) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / kLineCheckStep)));
  for (int i = 0; i <= n; ++i) {
    const Eigen::Vector2d q = a + (b - a) * (double(i) / n);
    if (!map.discFree(q.x(), q.y(), radius)) return false;
  }
  return true;
}

}  // namespace

std::optional<BranchStart> drawRecoveryStart(const RouteCurve& route, double step, int j,
                                             int branches, const sim::OccupancyMap& map,
                                             double radius, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto sign = [&] { return unit(rng) < 0.5 ? -1.0 : 1.0; };
  const double ahead = 2.0;  // m of route left after the state, at least
  for (int draw = 0; draw < kRecoveryDraws; ++draw) {
    // Slowed robots saw their past at a shorter step.
    const double kind = unit(rng);
    const bool stopped = kind >= 0.6 && kind < 0.8, slowed = kind >= 0.8;
    const double past_step = slowed ? step * (0.15 + 0.35 * unit(rng)) : step;
    const double before = (kBranchContextFrames - 1) * past_step;
    const double span = route.length() - before - ahead;
    if (span <= 0) return std::nullopt;
    const double s = before + span * (j + unit(rng)) / branches;
    std::vector<Pose2> past;
    for (int k = kBranchContextFrames - 1; k >= 0; --k)
      past.push_back(route.poseAt(s - k * past_step));
    double lateral = 0, heading_deg = 0;
    char what[96];
    if (kind < 0.35) {
      heading_deg = sign() * (15 + (kRecoveryMaxHeadingDeg - 15) * unit(rng));
      std::snprintf(what, sizeof what, "heading %+.0f deg", heading_deg);
    } else if (kind < 0.6) {
      lateral = sign() * (0.2 + (kRecoveryMaxLateral - 0.2) * unit(rng));
      heading_deg = 15 * (2 * unit(rng) - 1);
      std::snprintf(what, sizeof what, "lateral %+.2f m, heading %+.0f deg", lateral, heading_deg);
    } else if (stopped) {
      heading_deg = kRecoveryMaxHeadingDeg * (2 * unit(rng) - 1);
      std::snprintf(what, sizeof what, "stopped, heading %+.0f deg", heading_deg);
    } else {
      heading_deg = 45 * (2 * unit(rng) - 1);
      std::snprintf(what, sizeof what, "slowed to %.2f, heading %+.0f deg", past_step / step,
                    heading_deg);
    }
    const Pose2 offset = Pose2(0, lateral, 0) * Pose2(0, 0, heading_deg * M_PI / 180.0);
    std::vector<Pose2> context = perturbedContext(past, offset, stopped);
    bool free = true;
    for (const Pose2& q : context) free = free && map.discFree(q.x(), q.y(), radius);
    if (!free) continue;
    BranchStart start;
    start.state = context.back();
    context.pop_back();
    start.lead_in = std::move(context);
    start.arc_length = s;
    start.origin = what;
    return start;
  }
  return std::nullopt;
}

LearnerDrive driveLearner(Learner& learner, const std::shared_ptr<const sim::World>& world,
                          const sim::OccupancyMap& map, const RobotConfig& robot,
                          const RouteCurve& route, double speed, int wanted,
                          const LearnerDriveOptions& options) {
  LearnerDrive out;
  sim::SimOptions so;
  so.world = world;
  so.start = route.poseAt(0);
  so.seed = options.seed;
  so.realtime = false;
  so.render.threads = 2;
  sim::SimRobot sim(robot, so);
  const sim::Renderer goal_view(*world, robot.camera, so.render, robot.name);
  const auto controller = makeWaypointController(robot);
  const int context_length = std::max(1, learner.contextLength());
  const double step = speed / robot.frame_rate;
  const double time_limit = options.time_factor * route.length() / std::max(1e-3, speed) + 10.0;
  std::deque<std::pair<Pose2, cv::Mat>> context;
  std::vector<BranchStart> visited;
  double s = 0;
  Pose2 last = *so.start;
  sim.start();
  out.ended = "time limit";
  while (sim.trueTime() <= time_limit) {
    const auto frame = sim.nextFrame(1.0);
    if (!frame) {
      out.ended = "no frame";
      break;
    }
    bool collided = false;
    for (const auto& e : sim.pollEvents()) collided |= e.kind == RobotEvent::Kind::kCollision;
    const Pose2 pose = sim.truePose();
    out.driven += last.distanceTo(pose);
    last = pose;
    s = nearestArc(route, pose.translation(), s);
    const double off = (route.at(s) - pose.translation()).norm();
    context.emplace_back(pose, frame->image.clone());
    if (static_cast<int>(context.size()) > context_length) context.pop_front();
    if (static_cast<int>(context.size()) >= kBranchContextFrames &&
        map.discFree(pose.x(), pose.y(), robot.geometry.radius)) {
      BranchStart b;
      for (std::size_t i = context.size() - kBranchContextFrames; i + 1 < context.size(); ++i)
        b.lead_in.push_back(context[i].first);
      b.state = pose;
      b.arc_length = s;
      char what[96];
      std::snprintf(what, sizeof what, "learner at %.1f m, %.2f m off the route", s, off);
      b.origin = what;
      visited.push_back(std::move(b));
    }
    if (collided) {
      out.ended = "collision";
      break;
    }
    if (off > options.max_stray) {
      out.ended = "strayed";
      break;
    }
    if (s >= route.length() - kEndTolerance) {
      out.ended = "reached";
      break;
    }
    if (static_cast<int>(context.size()) < context_length) {
      sim.command(VelocityCommand::zero());  // a decision needs a full context
      continue;
    }
    std::vector<cv::Mat> frames;
    for (const auto& c : context) frames.push_back(c.second);
    const cv::Mat goal = goal_view.render(route.poseAt(s + options.goal_steps * step));
    sim.command(controller->compute(learner.waypoints(frames, goal), robot));
  }
  sim.stop();
  if (visited.empty() || wanted <= 0) return out;
  // Spread over the drive, and always the last.
  const int n = std::min<int>(wanted, static_cast<int>(visited.size()));
  for (int i = 0; i < n; ++i) {
    const std::size_t k =
        n == 1 ? visited.size() - 1
               : static_cast<std::size_t>(std::lround(double(i) * (visited.size() - 1) / (n - 1)));
    out.starts.push_back(visited[k]);
  }
  out.starts.back().origin += ", where its drive ended (" + out.ended + ")";
  return out;
}

std::optional<std::vector<Eigen::Vector2d>> expertPath(const BranchStart& start,
                                                       const RouteCurve& route,
                                                       const sim::RoutePlanner& planner,
                                                       double radius, std::uint64_t seed) {
  const Eigen::Vector2d here = start.state.translation();
  const double s = nearestArc(route, here, start.arc_length);
  if (lineFree(planner.map(), here, route.at(s), radius)) return route.from(s);
  const double rejoin = std::min(route.length(), s + kRejoinAhead);
  sim::RouteRequest req;
  req.from = here;
  req.to = route.at(rejoin);
  req.seed = seed;
  try {
    std::vector<Eigen::Vector2d> path = planner.plan(req).waypoints;
    const auto rest = route.from(rejoin);
    path.insert(path.end(), rest.begin() + 1, rest.end());
    if (path.size() < 2) return std::nullopt;
    return path;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace gnm
