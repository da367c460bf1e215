#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/pose.h"
#include "dataset/perturbed_states.h"
#include "robots/controllers/waypoint_controller.h"
#include "robots/robot_config.h"

namespace gnm {
namespace sim {
class OccupancyMap;
class RoutePlanner;
class World;
}  // namespace sim

// Where a branch of a drive starts (`gnm dataset collect --recovery`): the poses of the context
// that led to the state (oldest first, the state excluded), the state, where on the drive's
// route it is, and how it came about. An expert drives on from the state; its motion labels the
// branch.
struct BranchStart {
  std::vector<Pose2> lead_in;
  Pose2 state;
  double arc_length = 0;  // metres along the route of the place the state belongs to
  std::string origin;     // "heading +35 deg", "learner at 4.2 m, 0.8 m off the route", ...
};

constexpr int kBranchContextFrames = 6;  // the current frame and the training's 5 of context
constexpr double kRecoveryMaxHeadingDeg = 90;
constexpr double kRecoveryMaxLateral = 1.0;  // m

// Draws branch j of `branches` along a route: a place in the j-th equal stretch of it, and a
// state off the route there (turned, shifted, stopped or slowed; see CollectOptions::recovery)
// whose whole context keeps the robot's disc clear of obstacles. `step`: metres per frame of
// the drive. nullopt when no draw is free.
std::optional<BranchStart> drawRecoveryStart(const RouteCurve& route, double step, int j,
                                             int branches, const sim::OccupancyMap& map,
                                             double radius, std::mt19937_64& rng);

// A policy that drives from camera frames, for DAgger: the collector lets it drive a route and
// hands the states it reaches to the expert, whose motion from there labels them. Its
// waypoints go through the robot's own controller.
class Learner {
 public:
  virtual ~Learner() = default;
  virtual int contextLength() const = 0;  // frames per decision, the current one last
  // Waypoints toward `goal` from the context (oldest first, one frame apart).
  virtual std::vector<NormalisedWaypoint> waypoints(const std::vector<cv::Mat>& context,
                                                    const cv::Mat& goal) = 0;
};

struct LearnerDriveOptions {
  int goal_steps = 8;        // the goal image is the view this many frames further on the route
  double max_stray = 1.5;    // m off the route at which the drive ends (the expert takes over)
  double time_factor = 2.0;  // the drive ends after this x the route's time at the drive's speed
  std::uint64_t seed = 1;
};

// What a learner's drive along a route gave: the states it reached, `wanted` of them spread over
// the drive and always its last (where it strayed or struck something, the states a policy most
// needs labelled), and why it ended.
struct LearnerDrive {
  std::vector<BranchStart> starts;
  std::string ended;
  double driven = 0;  // metres
};

// Drives `learner` from the route's start, each decision toward the view `goal_steps` frames
// further on the route from the point nearest the robot (ground truth picks the goal here, as
// an operator would point at it; the learner sees only frames). Deterministic for a seed.
LearnerDrive driveLearner(Learner& learner, const std::shared_ptr<const sim::World>& world,
                          const sim::OccupancyMap& map, const RobotConfig& robot,
                          const RouteCurve& route, double speed, int wanted,
                          const LearnerDriveOptions& options);

// The expert's path from a branch's state: back to the route and along it to its end. From a
// state near the route, the route itself from its place (pure pursuit closes the gap); from one
// whose straight way back is blocked, a planned path to the route a little further on.
std::optional<std::vector<Eigen::Vector2d>> expertPath(const BranchStart& start,
                                                       const RouteCurve& route,
                                                       const sim::RoutePlanner& planner,
                                                       double radius, std::uint64_t seed);

}  // namespace gnm
