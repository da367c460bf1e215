#pragma once

#include <memory>
#include <string>

#include "app/robot_from_flags.h"
#include "policy/navigator_run.h"
#include "policy/navigator_setup.h"
#include "policy/run_log.h"
#include "robots/robot_config.h"

namespace gnm::app {

// `gnm navigate goal` as a use case: everything is loaded and checked before the robot moves,
// then one run to the goal.
struct GoalNavigationRequest {
  std::string robot;  // a name or a robot file
  RobotFlags flags;   // the simulator instead of the robot's driver
  std::string map, model;
  GoalSpec goal;
  NavigatorOptions navigator;
  SafetyOptions safety;
  bool log_frames = false;  // save every camera frame into the log
  std::string log_dir;      // empty: a new gnm-runs/navigate-TIME
};

class GoalNavigation {
 public:
  // Loads the robot file, the map and the model, checks and places the goal, opens the robot
  // and the run log; nothing moves. InputError (or ConfigError) for anything the request names
  // that is not there or not right.
  explicit GoalNavigation(const GoalNavigationRequest& request);

  const ResolvedGoal& goal() const { return goal_; }
  const RobotConfig& robot() const { return robot_; }
  const NavigatorSetup& setup() const { return *setup_; }
  const std::string& logDir() const { return log_dir_; }

  // Starts the robot and drives it to the goal. `hooks` brings the caller's on_step, on_event
  // and interrupt; the safety limits and the log's frames come from the request. The robot is
  // stopped and the log finished on every exit.
  NavigationResult run(NavigationRunOptions hooks);

 private:
  GoalNavigationRequest request_;
  RobotConfig robot_;
  std::unique_ptr<NavigatorSetup> setup_;
  OpenedRobot opened_;
  ResolvedGoal goal_;
  std::string log_dir_;
  std::unique_ptr<RunLog> log_;
};

}  // namespace gnm::app
