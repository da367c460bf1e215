#pragma once

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/pose.h"
#include "robots/robot.h"

namespace gnm {

// A navigation run's log: a directory
//
//   run.yaml       metadata: format gnm-run-log/1, created/finished (ISO 8601 UTC), robot and
//                  robot file, map, model, goal (kind node|name|image, the value given, the
//                  goal node), frame_rate, sim (world, start) when simulated, and at the end the
//                  outcome (reached, time_limit, lost, no_path, model_failure, no_frames,
//                  collision, interrupted; "running" while it runs), reason, steps, duration.
//   steps.jsonl    one JSON object a navigation step: t (robot-clock seconds since the start),
//                  seq, node (the localisation estimate or null), distance, best,
//                  best_distance, relocalised, lost, subgoal (null: the goal image), subgoal_
//                  distance, remaining, mode (driving|holding|recovering|stopped), v, vy, w (the
//                  command sent), odom [x, y, yaw], true_pose [x, y, yaw] (simulator only, written
//                  by the CLI for scoring and drawing; the navigator never sees it), bearing
//                  (rad, when measured), taught [x, y, yaw] and taught_remaining (when the taught
//                  path was tracked; its frame has the path's first node at the origin),
//                  mount_yaw (rad, the camera's estimated turn on its mount; with taught),
//                  parallax [x, y, yaw] (the robot seen from the taught path's reference node,
//                  when the images fixed it; parallax_motion true when the fix's structure came
//                  from the robot's own last frames rather than two map images), bridged (true
//                  while lost and driving the taught path on odometry), verified (true when feature
//                  matches overruled the model's place), context_span (seconds from the
//                  context's oldest frame to its newest: more than context_size periods where
//                  frames were dropped), compute_ms, why (an object: each navigator stage that
//                  decided something this step, localise, verify, gate, plan, taught, arrival,
//                  subgoal, approach, waypoints, limit, with its decision in words).
//   events.jsonl   one JSON object an event: t, kind, message.
//   frames/        (optional) NNNNNN.png, the camera frame of each step, by seq.
//
// Lines are flushed as they are written, so a killed run leaves a readable log; run.yaml says
// "running" then.
struct RunLogMeta {
  static constexpr const char* kFormat = "gnm-run-log/1";
  std::string created, finished;
  std::string robot, robot_file, map, model;
  std::string goal_kind, goal_value;
  long long goal_node = -1;
  double frame_rate = 0;
  std::string world;               // sim only
  std::optional<Pose2> sim_start;  // sim only
  std::string outcome = "running";
  std::string reason;
  std::size_t steps = 0;
  double duration = 0;
  bool frames = false;
};

struct RunLogStep {
  double t = 0;
  unsigned long long seq = 0;
  std::optional<long long> node;
  double distance = 0;
  long long best = -1;
  double best_distance = 0;
  bool relocalised = false;
  bool lost = false;
  std::optional<long long> subgoal;
  double subgoal_distance = 0;
  std::size_t remaining = 0;
  std::string mode = "driving";
  VelocityCommand command;
  Pose2 odometry;
  std::optional<Pose2> true_pose;
  std::optional<double> bearing;     // rad, + left: the visual bearing measured this step
  std::optional<Pose2> taught_pose;  // the dead-reckoned pose on the taught path (path frame)
  double taught_remaining = 0;       // metres along the taught path to its end
  std::optional<Pose2> parallax;     // the robot from the reference node's pose, when fixed
  bool parallax_motion = false;      // that fix's structure came from the robot's own motion
  double mount_yaw = 0;              // rad: the camera's estimated turn on its mount
  bool bridged = false;              // lost, driving the taught path on odometry
  bool verified = false;             // feature matches overruled the model's place
  double context_span = 0;           // s, the context's oldest frame to its newest
  double compute_ms = 0;
  // Each stage's decision this step, in the order they ran (stage, decision).
  std::vector<std::pair<std::string, std::string>> why;
};

struct RunLogEvent {
  double t = 0;
  std::string kind;
  std::string message;
};

struct RunLogData {
  RunLogMeta meta;
  std::vector<RunLogStep> steps;
  std::vector<RunLogEvent> events;
};

class RunLog {
 public:
  static constexpr const char* kMetaFile = "run.yaml";
  static constexpr const char* kStepsFile = "steps.jsonl";
  static constexpr const char* kEventsFile = "events.jsonl";
  static constexpr const char* kFramesDir = "frames";

  // Creates the directory (new, or an empty folder; InputError otherwise) and writes run.yaml.
  RunLog(std::filesystem::path dir, RunLogMeta meta);

  void step(const RunLogStep& step, const cv::Mat* frame = nullptr);
  void event(const RunLogEvent& event);
  // Writes the outcome into run.yaml.
  void finish(const std::string& outcome, const std::string& reason, double duration);

  const RunLogMeta& meta() const { return meta_; }
  const std::filesystem::path& dir() const { return dir_; }

  // Reads a run log directory; InputError naming the file and line for anything malformed.
  static RunLogData read(const std::filesystem::path& dir);
  static std::string stepJson(const RunLogStep& step);
  static std::string eventJson(const RunLogEvent& event);

 private:
  void writeMeta() const;

  std::filesystem::path dir_;
  RunLogMeta meta_;
  std::ofstream steps_, events_;
};

}  // namespace gnm
