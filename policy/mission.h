#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/pose.h"
#include "policy/navigator_setup.h"

namespace gnm {

// A mission file (YAML): a robot, a map, a model, an optional simulator world, and steps.
//
//   format: gnm-mission/1          # optional
//   robot: locobot                 # a robot name or file (a relative file: from this file)
//   map: ../maps/office            # map directory, relative to this file
//   model: ../models/gnm_sim.yaml  # model bundle, relative to this file
//   sim:                           # optional: drive the simulator instead of the robot's driver
//     world: ../worlds/office.ot
//     start: [1.0, 2.0, 0.0]       # optional, x, y (m), yaw (rad); default: the teach start
//     seed: 1                      # optional
//   log: runs/office               # optional run log folder (default gnm-runs/mission-TIME)
//   defaults:                      # optional, for every go step
//     time_limit: 120              # seconds of robot time (default 300)
//     on_failure: abort            # abort | skip | retry N (default abort); retry N tries
//                                  # again up to N times, then aborts
//   steps:
//     - go: {node: 12}             # or {name: kitchen} or {image: goal.png}
//       time_limit: 60
//       on_failure: retry 2
//     - wait: 3                    # seconds, the robot stopped
//     - repeat: 2                  # the nested steps, this many times
//       steps:
//         - go: {name: dock}
//
// A simulated robot starts where a user would put it: at sim.start, or else at the map's first
// node (the first traversal's start, which `gnm map record --sim` keeps in the map), moved by
// Gaussian noise of 0.1 m per axis and 5 degrees drawn from the seed, as a person putting it
// down would (sim::StartNoise; redrawn while it overlaps something). A map that does not keep
// that pose (recorded before it was kept, on hardware, imported) needs sim.start. A real robot
// starts where it stands.
//
// load() checks the whole file (keys, types, ranges, files that must exist) and
// validateMission() every goal against the map, and checkMissionRoutes() that every go step can
// be planned from where the robot will be, before the robot moves; every problem is a
// ConfigError naming file:line and the dotted key.
struct MissionStep {
  enum class Kind { kGo, kWait, kRepeat };
  enum class OnFailure { kAbort, kSkip, kRetry };
  Kind kind = Kind::kGo;
  std::string label;  // "steps[2]", "steps[3].steps[0]"
  int line = 0;
  GoalSpec goal;          // go
  double time_limit = 0;  // go
  OnFailure on_failure = OnFailure::kAbort;
  int retries = 0;                 // on_failure retry N
  double seconds = 0;              // wait
  int times = 0;                   // repeat
  std::vector<MissionStep> steps;  // repeat
};

struct Mission {
  static constexpr const char* kFormat = "gnm-mission/1";
  static constexpr double kDefaultTimeLimit = 300.0;
  // Waits and time limits are finite and physical: at least one hundredth of a second (a limit
  // of 1e-320 s is a typo, not a request), under about eleven days.
  static constexpr double kMinSeconds = 0.01, kMaxSeconds = 1e6;

  std::string file;
  std::string robot, map, model, world, log;  // paths resolved against the file's folder
  std::optional<Pose2> start;
  std::uint64_t seed = 1;
  std::vector<MissionStep> steps;
  int robot_line = 0, map_line = 0, model_line = 0, world_line = 0, start_line = 0;

  static Mission load(const std::string& path);
  // Every go step, with repeats expanded.
  std::size_t goCount() const;
};

// Checks every go step's goal against the opened map (node ids, names, image files).
void validateMission(const Mission& mission, const NavigatorSetup& setup);

// Checks that every go step can be planned on the map from where the robot will be: `start`
// (the node it starts at, when known) for the first, each earlier step's goal for the rest (a
// step that fails leaves the robot elsewhere; this checks the mission as written). Image goals
// are placed in the map as the run will place them (a photo the navigator refuses is reported
// here). A missing direction or an unreachable goal is a ConfigError at the step's line that
// says how to fix the map (mapping/path_explanation.h). Changes the navigator's goal.
void checkMissionRoutes(const Mission& mission, NavigatorSetup& setup, std::optional<NodeId> start);

const char* toString(MissionStep::OnFailure f);

}  // namespace gnm
