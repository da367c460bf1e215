#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/pose.h"
#include "eval/scoring.h"
#include "eval/suite.h"
#include "mapping/topo_map.h"
#include "policy/gnm_model.h"
#include "policy/navigator.h"
#include "policy/run_log.h"
#include "robots/robot_config.h"
#include "robots/sim/world.h"
#include "robots/teleop/teleop_path.h"

namespace gnm::eval {

// The scripted operator looks this far ahead on a teach route (m): shorter than the path
// teleop's default so that the teach traversal keeps to the planned clearance through doors.
inline constexpr double kTeachLookahead = 0.4;

// A teach route for one robot in one world: the `index`-th route of `spec` (RoutePlanner, with
// the spec's margin), as a scripted-teleop path. nullopt (and `why`) when none was found.
std::optional<TeleopPath> planTeachRoute(const sim::World& world, const RobotConfig& robot,
                                         const RouteSpec& spec, int index, int attempt,
                                         std::string* why);

// A node as the teach drive recorded it, with the true pose it was taken at.
struct TeachNode {
  NodeId id = -1;
  Pose2 pose;
  cv::Mat image;
};

// The teach traversal: the scripted operator drives `path` in the simulator (true pose, as a
// person at the controls sees the world) while the Recorder saves a node every second into a
// new chain map at `map_dir` (the authors' topomap), or a new traversal of the map there
// (`append`); the last frame is the goal image.
struct TeachRun {
  TeleopPath path;
  std::filesystem::path map_dir;
  std::filesystem::path goal_image;
  Polyline route;  // true positions, one per frame, start to goal
  Pose2 start, goal;
  double duration = 0;  // robot seconds
  std::size_t collisions = 0;
  bool completed = false;  // reached the route's end without touching anything
  std::string outcome;     // the teleop's: reached, stalled, ...
  NodeId first_node = -1, last_node = -1;
  std::size_t nodes = 0;
  int traversal = -1;               // the map's traversal id
  std::vector<TeachNode> node_log;  // every node of this traversal, in capture order
  double length() const { return polylineLength(route); }
};
TeachRun recordTeach(std::shared_ptr<const sim::World> world, const RobotConfig& robot,
                     const TeleopPath& path, const std::filesystem::path& map_dir,
                     std::uint64_t seed, bool append = false);

// This project's map from a teach chain: a copy at `out_dir`, pruned and then linked with the
// model, with the node embeddings saved so navigation starts with them.
struct MapBuild {
  std::size_t nodes_before = 0, nodes_after = 0, links = 0;
  std::size_t posed_links = 0;  // node pairs between traversals given a relative pose
};
MapBuild buildGnmMap(const std::filesystem::path& chain_dir, const std::filesystem::path& out_dir,
                     GnmModel& model);

// One episode of a scenario: where the robot is put and the goal photo it is given. Ground
// truth, for setting the episode up and scoring it.
struct EpisodeTask {
  std::string name;  // g0, g1, ...
  Pose2 start;
  bool start_noise = true;  // draw the suite's start noise around `start` (teach starts)
  Pose2 goal;               // where the goal photo was taken
  std::filesystem::path goal_image;
  bool goal_in_map = true;  // false for an absent goal
  NodeId goal_node = -1;    // the node whose own image the goal is, if any
  NodeId start_node = -1;   // the teach start's node (repeat), for the authors' recipe
  Polyline reference;       // progress is measured along it: the teach route or the shortest
  double shortest = 0;      // metres of the free-space planner's path from start to goal
  double time_limit = 0;    // robot seconds
  std::string describe;     // "goal: node 41 of traversal 1, 6.2 m from the start"
};

// The repeat task of a teach traversal: from its start (with the suite's noise) to its last
// frame, progress along the teach route; the time limit from `limits` and its duration.
EpisodeTask repeatTask(const TeachRun& teach, const EpisodeLimits& limits);

struct EpisodeSpec {
  std::string id;  // world/robot/route/degradation/method
  // The world driven in; where the degradations add objects or people, already changed
  // (sim::changeAppearance) beside the teach routes.
  std::shared_ptr<const sim::World> world;
  std::string world_file;  // for the run log
  RobotConfig robot;
  Method method = Method::kGnm;
  sim::Degradations degradations;
  StartNoise start_noise;
  EpisodeLimits limits;
  double success_radius = 1.0;
  std::filesystem::path map_dir;  // the map this method navigates over
  std::filesystem::path run_dir;  // the run log (new)
  std::uint64_t seed = 1;
  // Observers of the navigation run (the demo prints them); optional.
  std::function<void(const RunLogStep&, const NavigatorStep&)> on_step;
  std::function<void(const RunLogEvent&)> on_event;
};

struct EpisodeResult {
  std::string outcome;  // the navigation run's (reached, collision, time_limit, ...)
  std::string reason;
  bool reached = false;        // the navigator stopped, saying it was at the goal
  bool success = false;        // see judgeEpisode: reached within the radius, or an absent refused
  bool false_arrival = false;  // said reached, farther than the radius (or the goal is absent)
  bool refused = false;        // declined the goal without driving off
  double driven = 0;           // true metres driven
  double spl = 0;              // success weighted by the shortest path over the driven one
  // Predicted steps from the node the goal photo was matched to (-1: no match, or refused).
  double goal_match_distance = -1;
  double final_distance = 0;  // metres from the goal pose at the end (ground truth)
  double progress = 0;        // fraction of the teach route covered toward the goal
  std::size_t collisions = 0;
  double path_ratio = 0;  // metres driven over the teach route's length
  double time = 0;        // robot seconds
  std::size_t steps = 0;
  double step_ms = 0;          // mean navigator step time (localise + act)
  Pose2 start;                 // true start pose, noise included
  double start_clearance = 0;  // metres from the body's edge to the nearest obstacle there
  std::size_t map_nodes = 0;
};

// Navigates from the task's start (with the spec's Gaussian pose noise where the task asks for
// it) to its goal image over spec.map_dir, with the degradations, and scores the run (see
// judgeEpisode). The authors' recipe is given the task's start and goal nodes where it has them
// (a repeat), else it resolves the goal image to a node itself. Ground truth is read here for
// the start, the score and the run log only.
EpisodeResult runEpisode(const EpisodeSpec& spec, const EpisodeTask& task, GnmModel& model);

}  // namespace gnm::eval
