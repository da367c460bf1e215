#include "dataset/perturbed_states.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "core/errors.h"
#include "robots/sim/renderer.h"
#include "robots/sim/route_planner.h"

namespace gnm {
namespace {

constexpr double kRouteMargin = 0.1;    // m of clearance routes keep beyond the robot's radius
constexpr int kRouteTriesPerRoute = 4;  // planning attempts per route wanted before giving up
constexpr int kMaxGoalSteps = 40;
constexpr int kMaxContextFrames = 32;

}  // namespace

RouteCurve::RouteCurve(std::vector<Eigen::Vector2d> points) : points_(std::move(points)) {
  if (points_.empty()) throw std::invalid_argument("RouteCurve: a route needs a point");
  cumulative_.push_back(0);
  for (std::size_t i = 1; i < points_.size(); ++i)
    cumulative_.push_back(cumulative_.back() + (points_[i] - points_[i - 1]).norm());
}

Eigen::Vector2d RouteCurve::at(double s) const {
  if (points_.size() == 1) return points_[0];
  s = std::clamp(s, 0.0, length());
  const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), s);
  const std::size_t i = std::min<std::size_t>(std::max<std::ptrdiff_t>(1, it - cumulative_.begin()),
                                              points_.size() - 1);
  const double seg = cumulative_[i] - cumulative_[i - 1];
  const double f = seg > 0 ? (s - cumulative_[i - 1]) / seg : 0.0;
  return points_[i - 1] + f * (points_[i] - points_[i - 1]);
}

Pose2 RouteCurve::poseAt(double s) const {
  const Eigen::Vector2d p = at(s);
  const Eigen::Vector2d d = at(s + kHeadingBaseline) - at(s - kHeadingBaseline);
  return Pose2(p.x(), p.y(), std::atan2(d.y(), d.x()));
}

std::vector<Eigen::Vector2d> RouteCurve::from(double s) const {
  std::vector<Eigen::Vector2d> out = {at(s)};
  for (std::size_t i = 0; i < points_.size(); ++i)
    if (cumulative_[i] > s) out.push_back(points_[i]);
  if (out.size() == 1) out.push_back(points_.back());
  return out;
}

Pose2 perturbationOffset(const Perturbation& p) {
  return p.kind == PerturbationKind::kLateral ? Pose2(0, p.value, 0)
                                              : Pose2(0, 0, p.value * std::numbers::pi / 180.0);
}

std::vector<Pose2> perturbedContext(const std::vector<Pose2>& past, const Pose2& offset,
                                    bool stopped) {
  if (past.empty()) return {};
  const Pose2 state = past.back() * offset;
  if (stopped) return std::vector<Pose2>(past.size(), state);
  const Pose2 moved = state * past.back().inverse();
  std::vector<Pose2> out;
  out.reserve(past.size());
  for (const Pose2& q : past) out.push_back(moved * q);
  return out;
}

std::string toString(PerturbationKind kind) {
  switch (kind) {
    case PerturbationKind::kHeading:
      return "heading";
    case PerturbationKind::kLateral:
      return "lateral";
    case PerturbationKind::kStopped:
      return "stopped";
  }
  return "?";
}

PerturbedStateSampler::PerturbedStateSampler(const sim::World& world, const RobotConfig& robot,
                                             PerturbedStateOptions options)
    : world_(world), robot_(robot), options_(std::move(options)) {
  const auto& o = options_;
  if (o.bases < 1) throw InputError("states: give at least one place to perturb");
  if (o.bases_per_route < 1) throw InputError("states per route: give at least one");
  if (o.context_frames < 1 || o.context_frames > kMaxContextFrames)
    throw InputError("context frames: expected 1 to " + std::to_string(kMaxContextFrames) +
                     ", got " + std::to_string(o.context_frames));
  if (o.goal_steps < 1 || o.goal_steps > kMaxGoalSteps)
    throw InputError("--goal-steps: expected 1 to " + std::to_string(kMaxGoalSteps) +
                     " steps ahead, got " + std::to_string(o.goal_steps));
  if (!(o.route_length > 0) || !std::isfinite(o.route_length))
    throw InputError("--route-length: expected a positive number of metres");
  if (!(o.step >= 0) || !std::isfinite(o.step))
    throw InputError("step: expected metres >= 0 (0: the robot's own step)");
  if (o.perturbations.empty()) throw InputError("give at least one perturbation");
  for (const auto& p : o.perturbations) {
    const bool lateral = p.kind == PerturbationKind::kLateral;
    const double limit = lateral ? kMaxLateralOffset : kMaxHeadingOffsetDeg;
    if (!std::isfinite(p.value) || std::abs(p.value) > limit)
      throw InputError(toString(p.kind) + " offset " + std::to_string(p.value) +
                       ": expected at most " + std::to_string(limit) +
                       (lateral ? " m" : " degrees") + " either way");
  }
  step_ = o.step > 0 ? o.step : kSpeedFraction * robot_.metresPerWaypointUnit();
  if (!(step_ > 0)) throw InputError(robot_.name + ": max_v and frame_rate give no step length");
  const std::string where = robot_.file.empty() ? robot_.name : robot_.file;
  sim::Renderer::checkSupported(robot_.camera, where);
  sim::RenderOptions ro;
  ro.threads = std::max(1, o.render_threads);
  renderer_ = std::make_unique<sim::Renderer>(world_, robot_.camera, ro, where);
  planner_ = std::make_unique<sim::RoutePlanner>(world_, robot_);
}

PerturbedStateSampler::~PerturbedStateSampler() = default;

bool PerturbedStateSampler::perturb(const std::vector<Pose2>& past, const Perturbation& p,
                                    const Pose2& goal, PerturbedState& out) const {
  out = PerturbedState{};
  out.perturbation = p;
  out.context_poses =
      perturbedContext(past, perturbationOffset(p), p.kind == PerturbationKind::kStopped);
  const Pose2& state = out.context_poses.back();
  for (const Pose2& q : out.context_poses)
    if (!planner_->map().discFree(q.x(), q.y(), robot_.geometry.radius)) return false;
  cv::Mat still;
  for (std::size_t i = 0; i < out.context_poses.size(); ++i) {
    if (p.kind == PerturbationKind::kStopped) {
      if (still.empty()) still = renderer_->render(state);
      out.context.push_back(still);
    } else {
      out.context.push_back(renderer_->render(out.context_poses[i]));
    }
  }
  const Eigen::Vector2d g = state.relative(goal).translation();
  out.goal_bearing = std::atan2(g.y(), g.x());
  out.goal_distance = g.norm();
  return true;
}

std::vector<ProbeBase> PerturbedStateSampler::sample() const {
  const auto& o = options_;
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double before = (o.context_frames - 1) * step_;  // route needed behind a place
  const double ahead = o.goal_steps * step_;             // and in front of it
  const int routes_wanted = (o.bases + o.bases_per_route - 1) / o.bases_per_route;
  const int max_tries = kRouteTriesPerRoute * routes_wanted;
  std::vector<ProbeBase> bases;
  int route_index = 0, tries = 0;
  while (static_cast<int>(bases.size()) < o.bases && tries < max_tries) {
    ++tries;
    sim::RouteRequest req;
    req.length = o.route_length;
    req.seed = rng();
    req.margin = kRouteMargin;
    sim::Route route;
    try {
      route = planner_->plan(req);
    } catch (const std::exception&) {
      continue;  // no route from these ends: draw others
    }
    const RouteCurve curve(route.waypoints);
    const double span = curve.length() - before - ahead;
    if (span <= 0) continue;
    const int here = std::min(o.bases_per_route, o.bases - static_cast<int>(bases.size()));
    for (int j = 0; j < here; ++j) {
      // Spread along the route: one place in each of `here` equal stretches.
      const double s = before + span * (j + unit(rng)) / here;
      ProbeBase b;
      b.route = route_index;
      b.arc_length = s;
      b.pose = curve.poseAt(s);
      b.goal_pose = curve.poseAt(s + ahead);
      b.goal = renderer_->render(b.goal_pose);
      std::vector<Pose2> past;
      for (int k = o.context_frames - 1; k >= 0; --k) past.push_back(curve.poseAt(s - k * step_));
      for (const auto& p : o.perturbations) {
        PerturbedState st;
        if (perturb(past, p, b.goal_pose, st))
          b.states.push_back(std::move(st));
        else
          ++b.skipped;
      }
      bases.push_back(std::move(b));
    }
    ++route_index;
  }
  if (bases.empty())
    throw InputError(world_.name() + ": no route of about " + std::to_string(o.route_length) +
                     " m for " + robot_.name + " in " + std::to_string(tries) +
                     " tries (a world too small or too cluttered for this robot?)");
  return bases;
}

}  // namespace gnm
