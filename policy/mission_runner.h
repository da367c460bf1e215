#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "policy/mission.h"
#include "policy/navigator_run.h"
#include "policy/navigator_setup.h"
#include "policy/run_log.h"
#include "robots/robot.h"

namespace gnm {

struct MissionStepResult {
  std::string label;  // "steps[2]" (with "#k" for the k-th repeat)
  std::string what;   // "go node 12", "wait 3 s"
  bool ok = false;
  bool skipped = false;  // failed, and on_failure said skip
  int attempts = 0;
  std::string outcome;  // reached, time_limit, ..., waited, interrupted
  std::string reason;
  double duration = 0;
  std::string log;  // the go step's last run log
};

struct MissionResult {
  bool completed = false;  // every step succeeded
  bool aborted = false;    // a failure (or Ctrl-C) ended the mission early
  std::string reason;
  std::vector<MissionStepResult> steps;
};

// Runs a validated mission's steps on a started robot, in order: go steps through
// runNavigation() (one run log each, made by `make_log`), waits with the robot stopped (frames
// still read, so a simulator's time passes), repeats, and each go step's on_failure (abort, skip,
// retry N). An interrupt ends the mission at once, the robot stopped.
class MissionRunner {
 public:
  // Makes the run log of one go attempt (name: "03-go-attempt-1"); may return null for none.
  using LogFactory = std::function<std::unique_ptr<RunLog>(
      const std::string& name, const GoalSpec& goal, const ResolvedGoal& resolved)>;
  using StepObserver = std::function<void(const MissionStepResult&)>;

  MissionRunner(const Mission& mission, NavigatorSetup& setup, Robot& robot,
                NavigationRunOptions options, LogFactory make_log, StepObserver on_step = {});

  MissionResult run();

 private:
  bool runSteps(const std::vector<MissionStep>& steps, const std::string& suffix);
  MissionStepResult go(const MissionStep& step, const std::string& label);
  MissionStepResult wait(const MissionStep& step, const std::string& label);
  bool interrupted() const { return options_.interrupt && options_.interrupt->load(); }

  const Mission& mission_;
  NavigatorSetup& setup_;
  Robot& robot_;
  NavigationRunOptions options_;
  LogFactory make_log_;
  StepObserver on_step_;
  MissionResult result_;
  int go_index_ = 0;
};

}  // namespace gnm
