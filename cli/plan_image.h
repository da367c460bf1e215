#pragma once

#include <string>

#include "cli/command_context.h"

namespace gnm::cli {

struct PlanImageArgs {
  std::string map, image;
  std::string robot, model;  // empty: the map's own (its metadata)
  bool json = false;
};

// Prints where the goal photo would be placed and why; 0 when the navigator would take it, 1
// when it would refuse it (no place of the map, or two).
int planToImage(CommandContext& ctx, const PlanImageArgs& a);

}  // namespace gnm::cli
