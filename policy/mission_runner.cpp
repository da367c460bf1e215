#include "policy/mission_runner.h"

#include <cstdio>

namespace gnm {

MissionRunner::MissionRunner(const Mission& mission, NavigatorSetup& setup, Robot& robot,
                             NavigationRunOptions options, LogFactory make_log,
                             StepObserver on_step)
    : mission_(mission),
      setup_(setup),
      robot_(robot),
      options_(std::move(options)),
      make_log_(std::move(make_log)),
      on_step_(std::move(on_step)) {}

MissionResult MissionRunner::run() {
  try {
    const bool ok = runSteps(mission_.steps, "");
    result_.completed = ok && !result_.aborted;
    if (result_.completed) {
      result_.reason = "every step succeeded";
    } else if (!result_.aborted) {
      result_.reason = "some steps failed and were skipped";
    }
  } catch (...) {
    robot_.stop();
    throw;
  }
  robot_.stop();
  return result_;
}

bool MissionRunner::runSteps(const std::vector<MissionStep>& steps, const std::string& suffix) {
  bool all_ok = true;
  for (const MissionStep& s : steps) {
    if (result_.aborted) return false;
    if (interrupted()) {
      result_.aborted = true;
      result_.reason = "interrupted (Ctrl-C)";
      return false;
    }
    const std::string label = s.label + suffix;
    if (s.kind == MissionStep::Kind::kRepeat) {
      for (int k = 0; k < s.times && !result_.aborted; ++k)
        all_ok = runSteps(s.steps, suffix + "#" + std::to_string(k + 1)) && all_ok;
      continue;
    }
    MissionStepResult r = s.kind == MissionStep::Kind::kGo ? go(s, label) : wait(s, label);
    all_ok = all_ok && r.ok;
    if (!r.ok) {
      if (r.outcome == "interrupted") {
        result_.aborted = true;
        result_.reason = "interrupted (Ctrl-C)";
      } else if (s.on_failure == MissionStep::OnFailure::kSkip) {
        r.skipped = true;
      } else {
        result_.aborted = true;
        result_.reason = label + " failed (" + r.outcome + "): " + r.reason;
      }
    }
    result_.steps.push_back(r);
    if (on_step_) on_step_(r);
  }
  return all_ok;
}

MissionStepResult MissionRunner::go(const MissionStep& s, const std::string& label) {
  MissionStepResult r;
  r.label = label;
  r.what = std::string("go ") + GoalSpec::kindName(s.goal.kind) + " " + s.goal.value;
  const int attempts = 1 + (s.on_failure == MissionStep::OnFailure::kRetry ? s.retries : 0);
  ++go_index_;
  for (int a = 1; a <= attempts; ++a) {
    r.attempts = a;
    const ResolvedGoal goal = setup_.setGoal(s.goal);
    char name[64];
    std::snprintf(name, sizeof name, "%02d-go-attempt-%d", go_index_, a);
    std::unique_ptr<RunLog> log = make_log_ ? make_log_(name, s.goal, goal) : nullptr;
    NavigationRunOptions o = options_;
    o.safety.time_limit = s.time_limit;
    const NavigationResult nr = runNavigation(robot_, setup_.navigator(), o, log.get());
    if (log) r.log = log->dir().string();
    r.outcome = toString(nr.outcome);
    r.reason = nr.reason;
    r.duration += nr.duration;
    r.ok = nr.reached();
    if (r.ok || nr.outcome == RunOutcome::kInterrupted) break;
  }
  return r;
}

MissionStepResult MissionRunner::wait(const MissionStep& s, const std::string& label) {
  MissionStepResult r;
  r.label = label;
  char what[48];
  std::snprintf(what, sizeof what, "wait %.1f s", s.seconds);
  r.what = what;
  r.attempts = 1;
  robot_.stop();
  const double t0 = robot_.clock().now();
  const double period = 1.0 / robot_.config().frame_rate;
  while (robot_.clock().now() - t0 < s.seconds) {
    if (interrupted()) {
      r.outcome = "interrupted";
      r.reason = "interrupted (Ctrl-C)";
      r.duration = robot_.clock().now() - t0;
      return r;
    }
    robot_.nextFrame(period);  // keeps a simulator's time going; the frame is not needed
    robot_.pollEvents();
    robot_.stop();
  }
  r.ok = true;
  r.outcome = "waited";
  r.duration = robot_.clock().now() - t0;
  return r;
}

}  // namespace gnm
