#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "robots/robot_config.h"
#include "robots/sim/degradations.h"
#include "robots/sim/start_noise.h"
#include "robots/sim/world_generator.h"

namespace gnm::eval {

// How the teach routes of a world are drawn (RoutePlanner): `count` routes of about `length`
// metres, seeds seed, seed + 1, ...; `margin` is the clearance kept beyond the robot's radius.
struct RouteSpec {
  int count = 2;
  double length = 6.0;
  std::uint64_t seed = 1;
  double margin = 0.15;
};

struct WorldSpec {
  std::string name;
  std::string file;  // a world file, or
  std::optional<sim::GeneratorOptions> generate;
  RouteSpec routes;  // gnm-eval/1 only: its repeat routes
  // gnm-eval/2: only these of the suite's scenarios and degradations run in this world (empty:
  // all of them).
  std::vector<std::string> scenarios, degradations;
  int line = 0;
};

struct RobotSpec {
  std::string name;    // as written in the suite (a catalogue name or a file)
  RobotConfig config;  // with the suite's odometry block applied, when it has one
};

// gnm: this navigator; authors: their deployment recipe (a chain topomap, node goals); policy:
// this navigator with the GNM's own waypoints alone (no taught-path replay).
enum class Method { kGnm, kAuthors, kPolicy };
const char* toString(Method m);

// The kinds of episode the mission benchmark asks (gnm-eval/2):
// - repeat: the route just taught, from near its start to its last frame;
// - cross: several traversals recorded separately into one map, start at the first one's start,
//   goal an image of another, so the plan must cross a link;
// - anywhere: start at a random mapped place (heading off), goal a photo near a mapped place
//   that is no node's own image;
// - absent: the goal photo is of a place the map never went; the right outcome is a refusal;
// - long: 30-80 m over three or more traversals chained end to start.
enum class ScenarioKind { kRepeat, kCross, kAnywhere, kAbsent, kLong };
const char* toString(ScenarioKind k);

// One kind of episode as a suite draws it: `maps` maps per (world, robot), each recorded from
// `traversals` teach traversals of about `length` metres (seeds seed + 100 * map + attempt), and
// `goals` start/goal pairs drawn on each map.
struct ScenarioSpec {
  std::string name;
  ScenarioKind kind = ScenarioKind::kRepeat;
  int traversals = 1;
  double length = 6.0;   // metres per traversal
  double overlap = 2.5;  // metres a later traversal drives along an earlier one (cross, long)
  int maps = 1;
  int goals = 1;
  std::uint64_t seed = 1;
  double margin = 0.15;          // clearance kept beyond the robot's radius by the teach routes
  double heading_noise_deg = 0;  // anywhere: the start heading is off by up to this
  int line = 0;
};

struct DegradationSpec {
  std::string name;
  sim::Degradations degradations;
};

using StartNoise = sim::StartNoise;  // a teach start's noise: 0.1 m per axis, 5 degrees

struct EpisodeLimits {
  // Navigation time limit: max(min_time, time_factor * the teach traversal's duration).
  double time_factor = 3.0;
  double min_time = 30.0;
  int lost_steps = 8;
};

// An evaluation suite, read and validated completely by load(): every problem is a ConfigError
// "file:line: key: expected ...". Paths in it are relative to the suite file. Two formats:
// gnm-eval/2 names its episode kinds under `scenarios:` (and may override the robots' odometry);
// gnm-eval/1 (below) is one `repeat` scenario drawn from each world's routes.
//
//   format: gnm-eval/2
//   model: ../models/gnm_sim.yaml
//   methods: [gnm, authors, policy]
//   robots: [locobot, jackal]
//   worlds:                 # `scenarios:` and `degradations:` limit a world to some of them
//     office_2001: {generate: {style: office, seed: 2001, size: [14, 12]}}
//     campus_2002: {generate: {style: campus, seed: 2002, size: [20, 20]}, scenarios: [long]}
//   scenarios:                          # named; kind repeat | cross | anywhere | absent | long
//     repeat: {kind: repeat, maps: 2, length: 6}
//     cross: {kind: cross, traversals: 3, length: 8, overlap: 2.5, goals: 2}
//     anywhere: {kind: anywhere, traversals: 2, length: 8, goals: 2, heading_noise_deg: 60}
//     absent: {kind: absent, traversals: 1, length: 8}
//     long: {kind: long, traversals: 3, length: 14}
//   odometry: {scale_error: 0.03}       # optional: overrides every robot's odometry block keys
//   degradations: {none: {}, changed: {exposure: -0.7, added_objects: 3, people: 2}}
//
//   format: gnm-eval/1
//   description: held-out worlds        # optional
//   model: ../models/gnm_sim.yaml
//   methods: [gnm, authors]             # gnm: this navigator; authors: their deployment recipe
//   robots: [locobot, tello]            # catalogue names or robot files
//   worlds:                             # named; a file or a generated world (seed >= 1000)
//     office_1001: {generate: {style: office, seed: 1001, size: [12, 10]}}
//     campus: {file: ../worlds/campus.ot, routes: {count: 1}}
//   routes: {count: 2, length: 6, seed: 1, margin: 0.15}   # defaults for every world
//   start_noise: {position: 0.1, yaw_deg: 5}
//   success_radius: 1.0                 # metres of true distance to the goal pose
//   limits: {time_factor: 3, min_time: 30, lost_steps: 8}
//   degradations:                       # named variants of the simulator's Degradations
//     none: {}
//     steering_clipped: {steer_scale: 0.5}
struct Suite {
  static constexpr const char* kFormat = "gnm-eval/1";
  static constexpr const char* kFormat2 = "gnm-eval/2";
  // Small seeds are what the examples, tests and demo generate; `gnm dataset collect` seeds its
  // worlds with 64-bit hashes of its own seed (mix(seed, 1000 + i)), practically never in
  // [1000, 2e9]. So a suite's generated world is neither a training nor a demo world.
  static constexpr std::uint64_t kMinHeldOutSeed = 1000;

  std::string file;
  std::string description;
  std::string model;
  std::vector<Method> methods;
  std::vector<RobotSpec> robots;
  std::vector<WorldSpec> worlds;
  std::vector<DegradationSpec> degradations;
  // gnm-eval/1: one repeat scenario per world's routes (and episode ids without its name).
  std::vector<ScenarioSpec> scenarios;
  int version = 2;
  StartNoise start_noise;
  double success_radius = 1.0;
  EpisodeLimits limits;

  static Suite load(const std::string& path);
  // The scenarios drawn in a world: `scenarios`, or for gnm-eval/1 the world's repeat routes.
  std::vector<ScenarioSpec> scenariosFor(const WorldSpec& world) const;
};

}  // namespace gnm::eval
