#pragma once

#include <string>

#include "policy/navigator.h"
#include "policy/navigator_run.h"
#include "policy/navigator_setup.h"
#include "policy/run_log.h"

namespace gnm::app {

// Text for people and scripts watching a run: the live status line and the JSON lines
// `navigate --json` and `mission run --json` print.

// The one-line live status: "t 12.3 s  node 14 (1.2)  subgoal 16 (2.8)  6 to go  v 0.18  w -0.05
// 9.7 Hz  driving"; rate_hz is the navigation steps per wall-clock second.
std::string statusLine(const RunLogStep& step, double rate_hz);

// One JSON line for --json: {"event": KIND, "t": ..., "message": ...}.
std::string eventJsonLine(const RunLogEvent& event);
// The closing JSON line: {"event": "result", "outcome": ..., "reached": ..., ...}.
std::string resultJsonLine(const NavigationResult& result, const std::string& goal,
                           const std::string& log_dir);

// What a navigation run's log says it was: the robot, the map and model as given, the goal as
// asked and the node it resolved to. The caller adds the world and the start when simulated.
RunLogMeta navigationLogMeta(const RobotConfig& robot, const std::string& map,
                             const std::string& model, const GoalSpec& goal, NodeId goal_node);

}  // namespace gnm::app
