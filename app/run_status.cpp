#include "app/run_status.h"

#include <cstdio>

#include "core/json_writer.h"

namespace gnm::app {

std::string statusLine(const RunLogStep& s, double rate_hz) {
  char node[48] = "node -", sub[48] = "subgoal -";
  if (s.node) std::snprintf(node, sizeof node, "node %lld (%.1f)", *s.node, s.distance);
  if (s.subgoal) {
    std::snprintf(sub, sizeof sub, "subgoal %lld (%.1f)", *s.subgoal, s.subgoal_distance);
  } else if (s.mode == "driving") {
    std::snprintf(sub, sizeof sub, "goal image (%.1f)", s.subgoal_distance);
  }
  char buf[256];
  std::snprintf(buf, sizeof buf, "t %6.1f s  %s  %s  %zu to go  v %+.2f  w %+.2f  %4.1f Hz  %s%s",
                s.t, node, sub, s.remaining, s.command.v, s.command.w, rate_hz, s.mode.c_str(),
                s.relocalised ? "  relocalised" : "");
  return buf;
}

std::string eventJsonLine(const RunLogEvent& e) {
  JsonWriter j;
  j.beginObject().field("event", e.kind).field("t", e.t).field("message", e.message).endObject();
  return j.str();
}

std::string resultJsonLine(const NavigationResult& r, const std::string& goal,
                           const std::string& log_dir) {
  JsonWriter j;
  j.beginObject().field("event", "result").field("outcome", toString(r.outcome));
  j.field("reached", r.reached()).field("reason", r.reason).field("goal", goal);
  j.field("steps", static_cast<long long>(r.steps)).field("duration", r.duration);
  j.key("last_node");
  r.last_node ? j.value(static_cast<long long>(*r.last_node)) : j.null();
  j.field("log", log_dir).endObject();
  return j.str();
}

RunLogMeta navigationLogMeta(const RobotConfig& robot, const std::string& map,
                             const std::string& model, const GoalSpec& goal, NodeId goal_node) {
  RunLogMeta meta;
  meta.robot = robot.name;
  meta.robot_file = robot.file;
  meta.map = map;
  meta.model = model;
  meta.goal_kind = GoalSpec::kindName(goal.kind);
  meta.goal_value = goal.value;
  meta.goal_node = goal_node;
  meta.frame_rate = robot.frame_rate;
  return meta;
}

}  // namespace gnm::app
