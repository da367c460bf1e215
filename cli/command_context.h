#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <iostream>

#include "core/logging.h"

namespace gnm::cli {

// Shared by every command group. A subcommand's CLI11 callback only records what to run; main()
// runs it after parsing, so logging is set up first and errors are reported in one place.
struct CommandContext {
  std::function<int()> run;
  std::ostream& out = std::cout;
};

// Each command group registers its subcommands here; one file per group (cli/<group>_commands.cpp).
void registerRobotsCommands(CLI::App& app, CommandContext& ctx);
void registerSimCommands(CLI::App& app, CommandContext& ctx);
void registerMapCommands(CLI::App& app, CommandContext& ctx);
void registerPlanCommands(CLI::App& app, CommandContext& ctx);
void registerModelCommands(CLI::App& app, CommandContext& ctx);
void registerDatasetCommands(CLI::App& app, CommandContext& ctx);
void registerNavigateCommands(CLI::App& app, CommandContext& ctx);
void registerMissionCommands(CLI::App& app, CommandContext& ctx);
void registerRunCommands(CLI::App& app, CommandContext& ctx);
void registerEvalCommands(CLI::App& app, CommandContext& ctx);

}  // namespace gnm::cli
