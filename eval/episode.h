#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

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

// A teach route for one robot in one world: the `index`-th route of `spec` (RoutePlanner, with
// the spec's margin), as a scripted-teleop path. nullopt (and `why`) when none was found.
std::optional<TeleopPath> planTeachRoute(const sim::World& world, const RobotConfig& robot,
                                         const RouteSpec& spec, int index, int attempt,
                                         std::string* why);

// The teach traversal: the scripted operator drives `path` in the simulator (true pose, as a
// person at the controls sees the world) while the Recorder saves a node every second into a
// new chain map at `map_dir` (the authors' topomap); the last frame is the goal image.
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
  double length() const { return polylineLength(route); }
};
TeachRun recordTeach(std::shared_ptr<const sim::World> world, const RobotConfig& robot,
                     const TeleopPath& path, const std::filesystem::path& map_dir,
                     std::uint64_t seed);

// This project's map from a teach chain: a copy at `out_dir`, pruned and then linked with the
// model, with the node embeddings saved so navigation starts with them.
struct MapBuild {
  std::size_t nodes_before = 0, nodes_after = 0, links = 0;
};
MapBuild buildGnmMap(const std::filesystem::path& chain_dir, const std::filesystem::path& out_dir,
                     GnmModel& model);

struct EpisodeSpec {
  std::string id;  // world/robot/route/degradation/method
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
  bool reached = false;       // the navigator stopped, saying it was at the goal
  bool success = false;       // reached, and truly within success_radius of the goal pose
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

// Navigates from near the teach start (Gaussian pose noise) to the goal image (gnm) or the last
// node (authors) over spec.map_dir, with the degradations, and scores the run against the teach
// traversal. Ground truth is read here for the start, the score and the run log only.
EpisodeResult runEpisode(const EpisodeSpec& spec, const TeachRun& teach, GnmModel& model);

}  // namespace gnm::eval
