#pragma once

#include <CLI/CLI.hpp>
#include <chrono>
#include <memory>
#include <string>

#include "cli/command_context.h"
#include "policy/gnm_model.h"

namespace gnm::cli {

// The `gnm map` subcommands live in three files: recording (map_record_command.cpp), the edit
// shell (map_edit_command.cpp) and the rest (map_commands.cpp, which registers them all).
void addRecordCommand(CLI::App* map, CommandContext& ctx);
void addEditCommand(CLI::App* map, CommandContext& ctx);

// What they share.
std::unique_ptr<GnmModel> loadMapModel(const std::string& path);  // InputError when none given
double secondsSince(std::chrono::steady_clock::time_point since);
// A map directory argument: the path as given, checked to exist.
CLI::Option* addMapArg(CLI::App* cmd, std::string& target);

}  // namespace gnm::cli
