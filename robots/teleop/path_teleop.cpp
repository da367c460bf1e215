#include "robots/teleop/path_teleop.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "robots/sim/ground_truth.h"
#include "robots/teleop/make_teleop.h"

namespace gnm {

PathTeleop::PathTeleop(const TeleopPath& path, const RobotConfig& robot, PoseSource pose)
    : path_(path), pose_(std::move(pose)) {
  if (path_.timed()) return;
  PurePursuit::Params p;
  p.speed = std::min(robot.max_v, path_.speed.value_or(robot.max_v));
  // Commands change once a frame: a robot that covers more than half the lookahead between two
  // of them overshoots every correction and orbits the path (a Jackal at 2 m/s and 4 Hz moves
  // 0.5 m a frame against a 0.4 m lookahead).
  if (robot.frame_rate > 0) p.speed = std::min(p.speed, 0.5 * path_.lookahead * robot.frame_rate);
  p.lookahead = path_.lookahead;
  p.goal_tolerance = path_.goal_tolerance;
  p.max_w = robot.max_w;
  if (robot.drive == DriveType::kAckermann) {
    p.turn_in_place = false;
    p.max_curvature = std::tan(robot.geometry.max_steer_deg * std::numbers::pi / 180.0) /
                      robot.geometry.wheelbase;
  }
  pursuit_.emplace(path_.waypoints, p);
}

std::optional<VelocityCommand> PathTeleop::next(const Frame& latest) {
  if (outcome_ != Outcome::kDriving) return std::nullopt;
  if (!t0_) {
    t0_ = latest.stamp;
    stall_since_ = latest.stamp;
  }
  elapsed_ = latest.stamp - *t0_;
  if (path_.timed()) {
    double t = 0;
    for (const auto& s : path_.segments) {
      if (elapsed_ < t + s.duration - 1e-9) return VelocityCommand{s.v, s.vy, s.w};
      t += s.duration;
    }
    outcome_ = Outcome::kFinished;
    return std::nullopt;
  }
  const VelocityCommand cmd = pursuit_->step(pose_());
  if (pursuit_->reached()) {
    outcome_ = Outcome::kReached;
    return std::nullopt;
  }
  if (pursuit_->progress() > stall_progress_ + kStallProgress) {
    stall_progress_ = pursuit_->progress();
    stall_since_ = latest.stamp;
  } else if (latest.stamp - stall_since_ > kStallSeconds) {
    outcome_ = Outcome::kStalled;
    return std::nullopt;
  }
  return cmd;
}

const char* PathTeleop::outcomeName() const {
  switch (outcome_) {
    case Outcome::kDriving:
      return "driving";
    case Outcome::kReached:
      return "reached the end of the path";
    case Outcome::kStalled:
      return "stalled (no progress along the path)";
    case Outcome::kFinished:
      return "finished the timed segments";
  }
  return "?";
}

double PathTeleop::progress() const { return pursuit_ ? pursuit_->progress() : elapsed_; }

void registerPathTeleop(TeleopRegistry& registry) {
  TeleopEntry entry;
  entry.usage = "path:FILE";
  entry.argument = TeleopEntry::Argument::kRequired;
  entry.make = [](const std::string& file, Robot& robot) -> std::unique_ptr<TeleopSource> {
    const TeleopPath path = TeleopPath::load(file);
    PathTeleop::PoseSource pose;
    if (GroundTruth* truth = groundTruthOf(robot)) {
      pose = [truth] { return truth->truePose(); };
    } else {
      spdlog::warn(
          "path teleop on a robot without ground truth: following the waypoints in the "
          "odometry frame");
      pose = [&robot] { return robot.odometry(); };
    }
    return std::make_unique<PathTeleop>(path, robot.config(), pose);
  };
  registry.add("path", std::move(entry));
}

}  // namespace gnm
