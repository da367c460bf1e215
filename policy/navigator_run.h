#pragma once

#include <atomic>
#include <functional>
#include <optional>
#include <string>

#include "policy/navigator.h"
#include "policy/run_log.h"
#include "policy/safety_monitor.h"
#include "robots/robot.h"

namespace gnm {

enum class RunOutcome {
  kReached,
  kTimeLimit,
  kLost,
  kNoPath,
  kModelFailure,
  kNoFrames,
  kNotConfirmed,  // near the goal by the map, but the camera never showed the goal's image
  kCollision,
  kInterrupted,
  kRobotFault,  // the driver gave up (a bridge died, a link was lost); it stopped the robot
};
const char* toString(RunOutcome outcome);

struct NavigationResult {
  RunOutcome outcome = RunOutcome::kTimeLimit;
  std::string reason;
  double duration = 0;  // robot-clock seconds
  std::size_t steps = 0;
  std::optional<NodeId> last_node;
  bool reached() const { return outcome == RunOutcome::kReached; }
};

struct NavigationRunOptions {
  SafetyOptions safety;
  // Set (e.g. by a SIGINT handler) to end the run: the robot is stopped first.
  const std::atomic<bool>* interrupt = nullptr;
  // Called for every step before it is logged: the CLI adds the simulator's true pose here, for
  // scoring and drawing only.
  std::function<void(RunLogStep&)> annotate;
  // Observers: each step (after the command was sent) and each event.
  std::function<void(const RunLogStep&, const NavigatorStep&)> on_step;
  std::function<void(const RunLogEvent&)> on_event;
  bool log_frames = false;
};

// The closed loop on a started robot: frames at the robot's rate into the navigator, its
// commands (clamped to the robot's limits) to the robot, and the safety rules around it (see
// SafetyOptions): late frames, model failures, lost -> recovery -> give up, collisions, a time
// limit and an interrupt each stop the robot. Every exit path stops the robot before returning
// (and before an exception leaves). `log` may be null; it is finished on every exit, "failed"
// with the error's message when an exception leaves.
NavigationResult runNavigation(Robot& robot, Navigator& navigator,
                               const NavigationRunOptions& options, RunLog* log);

}  // namespace gnm
