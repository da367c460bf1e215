#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

namespace gnm::cli {

// Option groups more than one command declares, declared once so that they read the same in
// every --help.

// A group of subcommands (`gnm map ...`): one of them must be given.
CLI::App* addCommandGroup(CLI::App& app, const std::string& name, const std::string& help);

// The robot a command drives (--robot) and the simulator instead of its driver (--sim, --start,
// --seed, --realtime).
struct RobotOptions {
  std::string robot;
  std::string world;  // --sim
  std::string start;
  std::uint64_t seed = 1;
  bool realtime = false;
};
void addRobotOptions(CLI::App* cmd, RobotOptions& options);

// A world file the command reads (--world, required).
CLI::Option* addWorldOption(CLI::App* cmd, std::string& world);
// A model bundle (--model).
CLI::Option* addModelOption(CLI::App* cmd, std::string& model,
                            const std::string& help = "Model bundle (NAME.yaml)");
// Machine-readable output (--json).
CLI::Option* addJsonFlag(CLI::App* cmd, bool& json, const std::string& help = "Print JSON");

}  // namespace gnm::cli
