#pragma once

#include <functional>
#include <optional>

#include "robots/robot_config.h"
#include "robots/teleop.h"
#include "robots/teleop/pure_pursuit.h"
#include "robots/teleop/teleop_path.h"

namespace gnm {

// A scripted operator driving a TeleopPath: waypoints by pure pursuit on a pose source (the
// simulator's true pose: the scripted human sees the world), or timed segments by the frames'
// stamps. next() returns nullopt when the path is done: reached, or stalled (no progress for
// kStallSeconds, e.g. blocked), or the segments' time is up.
class PathTeleop : public TeleopSource {
 public:
  static constexpr double kStallSeconds = 15.0;
  static constexpr double kStallProgress = 0.1;  // metres of progress that reset the stall clock
  enum class Outcome { kDriving, kReached, kStalled, kFinished };

  using PoseSource = std::function<Pose2()>;
  PathTeleop(const TeleopPath& path, const RobotConfig& robot, PoseSource pose);

  std::optional<VelocityCommand> next(const Frame& latest) override;
  Outcome outcome() const { return outcome_; }
  const char* outcomeName() const;
  double progress() const;  // metres along the waypoints, or seconds into the segments

 private:
  TeleopPath path_;
  PoseSource pose_;
  std::optional<PurePursuit> pursuit_;
  Outcome outcome_ = Outcome::kDriving;
  std::optional<double> t0_;
  double elapsed_ = 0;
  double stall_since_ = 0, stall_progress_ = 0;
};

}  // namespace gnm
