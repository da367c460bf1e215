#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "robots/robot_config.h"
#include "robots/sim/degradations.h"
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
  RouteSpec routes;
  int line = 0;
};

struct RobotSpec {
  std::string name;  // as written in the suite (a catalogue name or a file)
  RobotConfig config;
};

enum class Method { kGnm, kAuthors };
const char* toString(Method m);

struct DegradationSpec {
  std::string name;
  sim::Degradations degradations;
};

struct StartNoise {
  double position = 0.1;  // metres, standard deviation per axis
  double yaw_deg = 5.0;   // degrees, standard deviation
};

struct EpisodeLimits {
  // Navigation time limit: max(min_time, time_factor * the teach traversal's duration).
  double time_factor = 3.0;
  double min_time = 30.0;
  int lost_steps = 8;
};

// An evaluation suite (format gnm-eval/1), read and validated completely by load(): every problem
// is a ConfigError "file:line: key: expected ...". Paths in it are relative to the suite file.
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
  StartNoise start_noise;
  double success_radius = 1.0;
  EpisodeLimits limits;

  static Suite load(const std::string& path);
};

}  // namespace gnm::eval
