#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/pose.h"
#include "robots/robot_config.h"
#include "robots/sim/world.h"

namespace gnm {
namespace sim {
class Renderer;
class RoutePlanner;
}  // namespace sim

// How a state is moved off the route it was driving.
enum class PerturbationKind {
  kHeading,  // turned by `value` degrees (left positive), still moving as it was
  kLateral,  // shifted `value` metres sideways (left positive), heading along the route
  kStopped,  // standing still (every context frame the same), turned by `value` degrees
};
std::string toString(PerturbationKind kind);

struct Perturbation {
  PerturbationKind kind = PerturbationKind::kHeading;
  double value = 0;  // degrees (heading, stopped) or metres (lateral), signed, left positive
};

// A perturbed state with the context that really led to it: the route's own past motion,
// moved rigidly so that it ends at the perturbed pose (a robot that drifted off the route
// drove the route's shape, offset), or the same frame repeated for a stopped robot.
struct PerturbedState {
  Perturbation perturbation;
  std::vector<Pose2> context_poses;  // world poses, oldest first, the current one last
  std::vector<cv::Mat> context;      // the frames rendered there (8-bit BGR)
  // The goal's position in the current pose's frame, as a bearing (rad, left positive) and a
  // distance (m): the direction a robot in this state must head to reach the goal.
  double goal_bearing = 0;
  double goal_distance = 0;
};

// A route's waypoints as a curve parameterised by arc length.
class RouteCurve {
 public:
  explicit RouteCurve(std::vector<Eigen::Vector2d> points);
  double length() const { return cumulative_.back(); }
  Eigen::Vector2d at(double s) const;  // clamped to the ends
  // The pose at arc length s, facing along the route (the chord over kHeadingBaseline either
  // side, so that the waypoints' resampling kinks do not show as heading noise).
  Pose2 poseAt(double s) const;
  // The route from arc length s to its end: the point at s, then the waypoints beyond it.
  std::vector<Eigen::Vector2d> from(double s) const;

  static constexpr double kHeadingBaseline = 0.1;  // m either side of a point

 private:
  std::vector<Eigen::Vector2d> points_;
  std::vector<double> cumulative_;
};

// The poses of a context that ends in a perturbed state: `past` (a route's poses, oldest first,
// the unperturbed state last) moved rigidly so that its last pose becomes last * offset (a robot
// that drifted off the route drove the route's shape, offset), or, for a stopped robot, that
// one pose repeated.
std::vector<Pose2> perturbedContext(const std::vector<Pose2>& past, const Pose2& offset,
                                    bool stopped);
// The offset (in the state's own frame) that a perturbation applies.
Pose2 perturbationOffset(const Perturbation& p);

// One place on a route: its pose, the goal a few steps ahead on the route and the view from
// there (what a map recorded along the route would hold), and the perturbed states around it.
struct ProbeBase {
  int route = 0;                       // which planned route (0-based)
  double arc_length = 0;               // metres along it
  Pose2 pose;                          // on the route, facing along it
  Pose2 goal_pose;                     // goal_steps further along the route
  cv::Mat goal;                        // rendered at goal_pose
  std::vector<PerturbedState> states;  // in the order of the options' perturbations
  int skipped = 0;                     // perturbations whose context or pose overlapped an obstacle
};

struct PerturbedStateOptions {
  int bases = 20;           // places on routes to perturb
  int bases_per_route = 3;  // at most this many places a route (spread along it)
  int context_frames = 6;   // frames per context, the current one included
  double step = 0;          // metres between frames; 0: kSpeedFraction * max_v / frame_rate
  int goal_steps = 6;       // the goal is this many steps further along the route
  double route_length = 8;  // metres per planned route
  std::vector<Perturbation> perturbations;
  std::uint64_t seed = 1;
  int render_threads = 2;
};

// The speed (share of max_v) the probed robot is taken to drive at: the middle of the scripted
// operator's 0.6-1.0 x max_v (dataset/dataset_collector.cpp).
constexpr double kSpeedFraction = 0.8;
// Perturbations beyond these are not states a robot drives in (and lateral ones leave the room).
constexpr double kMaxHeadingOffsetDeg = 180;
constexpr double kMaxLateralOffset = 2.0;  // metres

// Places a simulated robot on collision-free routes of a world (the scripted operator's
// planner: ground truth, used here to make labelled states, never to drive) and makes
// perturbed states around places on them: the contexts are rendered along the motion that
// led to each state, and every pose of a context keeps the robot's disc clear of obstacles
// (those that do not are skipped and counted). Deterministic for a seed.
//
// For probing a policy (eval/policy_probe.h) and for recovery data: a state the operator never
// visits, with the true direction to a goal, labels what the policy should do there.
class PerturbedStateSampler {
 public:
  // Throws InputError for bad options or a camera the renderer cannot do. The world must
  // outlive the sampler.
  PerturbedStateSampler(const sim::World& world, const RobotConfig& robot,
                        PerturbedStateOptions options);
  ~PerturbedStateSampler();

  // Throws InputError when the world holds no route of the options' length for this robot.
  std::vector<ProbeBase> sample() const;

  double step() const { return step_; }

 private:
  // The state at a place of a route under a perturbation; false (and nothing rendered) when a
  // pose of its context leaves the robot's disc overlapping an obstacle.
  bool perturb(const std::vector<Pose2>& past, const Perturbation& p, const Pose2& goal,
               PerturbedState& out) const;

  const sim::World& world_;
  RobotConfig robot_;
  PerturbedStateOptions options_;
  double step_;
  std::unique_ptr<sim::RoutePlanner> planner_;
  std::unique_ptr<sim::Renderer> renderer_;
};

}  // namespace gnm
