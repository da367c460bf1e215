#include "policy/navigator_run.h"

#include <chrono>
#include <cstdio>

#include "mapping/path_explanation.h"
#include "mapping/planner.h"
#include "robots/controllers/command_limits.h"

namespace gnm {

const char* toString(RunOutcome outcome) {
  switch (outcome) {
    case RunOutcome::kReached:
      return "reached";
    case RunOutcome::kTimeLimit:
      return "time_limit";
    case RunOutcome::kLost:
      return "lost";
    case RunOutcome::kNoPath:
      return "no_path";
    case RunOutcome::kModelFailure:
      return "model_failure";
    case RunOutcome::kNoFrames:
      return "no_frames";
    case RunOutcome::kNotConfirmed:
      return "not_confirmed";
    case RunOutcome::kCollision:
      return "collision";
    case RunOutcome::kInterrupted:
      return "interrupted";
    case RunOutcome::kRobotFault:
      return "robot_fault";
  }
  return "?";
}

namespace {

std::string fmt(const char* f, double a) {
  char buf[96];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

class Loop {
 public:
  Loop(Robot& robot, Navigator& nav, const NavigationRunOptions& o, RunLog* log)
      : robot_(robot), nav_(nav), o_(o), log_(log), safety_(robot.config(), o.safety) {}

  NavigationResult run() {
    try {
      return loop();
    } catch (...) {
      robot_.stop();
      throw;
    }
  }

 private:
  double now() { return robot_.clock().now(); }

  void event(const std::string& kind, const std::string& message) {
    const RunLogEvent e{now() - t0_, kind, message};
    if (log_) log_->event(e);
    if (o_.on_event) o_.on_event(e);
  }

  NavigationResult end(RunOutcome outcome, const std::string& reason) {
    robot_.stop();  // first, whatever happens next
    result_.outcome = outcome;
    result_.reason = reason;
    result_.duration = now() - t0_;
    event(toString(outcome), reason);
    return result_;
  }

  NavigationResult loop() {
    t0_ = now();
    safety_.startClock(t0_);
    const RobotConfig& cfg = robot_.config();
    event("start", "goal node " + std::to_string(nav_.goal()) +
                       (nav_.hasGoalImage() ? " (goal image)" : ""));
    bool late = false;
    warned_unconfirmed_ = false;
    while (true) {
      if (o_.interrupt && o_.interrupt->load())
        return end(RunOutcome::kInterrupted, "interrupted (Ctrl-C): the robot was stopped");
      if (safety_.timeUp(now()))
        return end(RunOutcome::kTimeLimit,
                   fmt("the time limit of %.1f s was reached", o_.safety.time_limit));
      std::optional<Frame> frame;
      try {
        frame = robot_.nextFrame(safety_.frameTimeout());
      } catch (const RobotFault& e) {
        for (const RobotEvent& ev : robot_.pollEvents())
          if (ev.kind != RobotEvent::Kind::kFault) event("info", ev.message);
        return end(RunOutcome::kRobotFault, std::string("robot fault: ") + e.what());
      }
      for (const RobotEvent& e : robot_.pollEvents()) {
        if (e.kind == RobotEvent::Kind::kCollision) {
          event("collision", e.message);
          if (o_.safety.stop_on_collision)
            return end(RunOutcome::kCollision, "collision: " + e.message);
        } else {
          event(e.kind == RobotEvent::Kind::kFault ? "fault" : "info", e.message);
        }
      }
      if (!frame) {
        robot_.stop();
        if (!late)
          event("frames_late",
                fmt("no camera frame within %.2f s: robot stopped", safety_.frameTimeout()));
        late = true;
        if (safety_.framesGivenUp(now()))
          return end(RunOutcome::kNoFrames,
                     fmt("no camera frame for %.1f s", o_.safety.no_frames_give_up));
        continue;
      }
      if (late) event("frames_resumed", "camera frames are arriving again");
      late = false;
      safety_.frameArrived(now());

      const auto c0 = std::chrono::steady_clock::now();
      NavigatorStep step;
      try {
        step = nav_.step(*frame);
        safety_.modelOk();
      } catch (const std::exception& e) {
        robot_.stop();
        event("model_failure", std::string(e.what()) + ": robot stopped");
        if (safety_.modelFailed())
          return end(RunOutcome::kModelFailure, "the model failed " +
                                                    std::to_string(safety_.modelFailures()) +
                                                    " times in a row: " + e.what());
        continue;
      }
      const double compute_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - c0).count();
      if (!step.ready) {
        robot_.stop();  // filling the context: hold still
        continue;
      }
      ++result_.steps;
      if (step.localization.node) result_.last_node = step.localization.node;
      if (step.replanned) event("plan", std::to_string(step.remaining) + " nodes to the goal");
      if (step.unconfirmed_end && !warned_unconfirmed_) {
        warned_unconfirmed_ = true;
        event("info", "near the goal by the map, not reached: " + step.arrival +
                          "; approaching on the goal's image");
      }

      RunLogStep rec;
      rec.t = frame->stamp - t0_;
      rec.seq = frame->sequence;
      if (step.localization.node) rec.node = *step.localization.node;
      rec.distance = step.localization.distance;
      rec.best = step.localization.best;
      rec.best_distance = step.localization.best_distance;
      rec.relocalised = step.localization.relocalised;
      rec.lost = step.lost || step.no_path;
      if (step.subgoal) rec.subgoal = *step.subgoal;
      rec.subgoal_distance = step.subgoal_distance;
      rec.remaining = step.remaining;
      rec.odometry = frame->odometry;
      rec.bearing = step.bearing;
      rec.taught_pose = step.taught_pose;
      rec.taught_remaining = step.taught_remaining;
      rec.parallax = step.parallax;
      rec.parallax_motion = step.parallax_motion;
      rec.mount_yaw = step.mount_yaw;
      rec.bridged = step.bridged;
      rec.verified = step.verified;
      rec.context_span = step.context_span;
      rec.compute_ms = compute_ms;
      for (const StageDecision& d : step.decisions) rec.why.emplace_back(d.stage, d.decision);

      VelocityCommand cmd;
      bool finished = false;
      RunOutcome outcome = RunOutcome::kReached;
      std::string reason;
      if (step.reached) {
        rec.mode = "stopped";
        finished = true;
        reason = step.arrival.empty()
                     ? "localised at the goal node " + std::to_string(nav_.goal()) +
                           fmt(", %.2f steps away", step.subgoal_distance)
                     : "at the goal node " + std::to_string(nav_.goal()) + ": " + step.arrival;
      } else if (step.approach_failed) {
        rec.mode = "stopped";
        finished = true;
        outcome = RunOutcome::kNotConfirmed;
        reason = "near the goal node " + std::to_string(nav_.goal()) +
                 " by the map, but the final approach did not bring the goal's image into view (" +
                 step.arrival + "): stopped";
      } else {
        const SafetyMonitor::Mode before = safety_.mode();
        const SafetyMonitor::Mode mode = safety_.localised(step.lost || step.no_path);
        if (mode == SafetyMonitor::Mode::kDriving) {
          if (before == SafetyMonitor::Mode::kRecovering)
            event("recovered", "localised again at node " + std::to_string(*rec.node));
          cmd = step.command;
          rec.mode = "driving";
        } else if (mode == SafetyMonitor::Mode::kRecovering) {
          if (before != SafetyMonitor::Mode::kRecovering)
            event("recovery", std::string(step.no_path ? "no path to the goal" : "lost") + " for " +
                                  std::to_string(safety_.lostSteps()) +
                                  " steps: " + SafetyMonitor::recoveryName(cfg.drive));
          cmd = safety_.recoveryCommand();
          rec.mode = "recovering";
        } else {
          rec.mode = "stopped";
          finished = true;
          outcome = step.no_path ? RunOutcome::kNoPath : RunOutcome::kLost;
          reason = step.no_path ? noPathReason(rec.node)
                                : "lost (no map node matched), even after recovery";
        }
        if (!finished && mode == SafetyMonitor::Mode::kDriving && (step.lost || step.no_path)) {
          cmd = VelocityCommand::zero();  // lost but not yet recovering: hold still
          rec.mode = "holding";
        }
      }
      cmd = clampCommand(cmd, cfg);
      if (finished) {
        robot_.stop();
      } else {
        robot_.command(cmd);
      }
      rec.command = cmd;
      if (o_.annotate) o_.annotate(rec);
      if (log_) log_->step(rec, o_.log_frames ? &frame->image : nullptr);
      if (o_.on_step) o_.on_step(rec, step);
      if (finished) return end(outcome, reason);
    }
  }

  // Why the navigator found no path, in words that say how to fix the map when it lacks the
  // direction (mapping/path_explanation.h).
  std::string noPathReason(std::optional<long long> node) const {
    const TopoMap& map = nav_.map();
    if (node && map.hasNode(*node) && map.hasNode(nav_.goal()) &&
        !Planner(map).plan(*node, nav_.goal()))
      return explainNoPath(map, *node, nav_.goal()) + " (even after recovery)";
    return "no path from the robot's node to the goal, even after recovery";
  }

  Robot& robot_;
  Navigator& nav_;
  const NavigationRunOptions& o_;
  RunLog* log_;
  SafetyMonitor safety_;
  double t0_ = 0;
  NavigationResult result_;
  bool warned_unconfirmed_ = false;  // the unconfirmed end was reported
};

}  // namespace

NavigationResult runNavigation(Robot& robot, Navigator& navigator,
                               const NavigationRunOptions& options, RunLog* log) {
  NavigationResult result;
  try {
    result = Loop(robot, navigator, options, log).run();
  } catch (const std::exception& e) {
    if (log) log->finish("failed", e.what(), 0);
    throw;
  }
  if (log) log->finish(toString(result.outcome), result.reason, result.duration);
  return result;
}

}  // namespace gnm
