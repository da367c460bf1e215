#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "cli/command_context.h"

namespace gnm::cli {

struct DemoMissionArgs {
  std::string out;                    // a new or empty folder
  std::string model;                  // the model bundle for pruning, linking and the navigator
  std::optional<std::uint64_t> seed;  // the simulator's seed (default: the mission's)
  std::optional<double> time_limit;   // robot seconds for every go step (default: the mission's)
  bool json = false;
};

// gnm demo --mission: builds the patrol's world and map in `out` with the steps of
// examples/missions/office_patrol.yaml's header, runs that mission on it (each step printed as it
// ends) and draws every go step's path on one floor plan (out/patrol.png). Returns the mission's
// exit code: 0 when it completed, 1 when not.
int demoMission(CommandContext& ctx, const DemoMissionArgs& args);

}  // namespace gnm::cli
