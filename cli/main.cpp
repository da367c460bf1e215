#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "cli/command_context.h"
#include "core/errors.h"
#include "core/logging.h"
#include "robots/controllers/make_controller.h"
#include "robots/driver_registry.h"
#include "robots/sim/world_generator.h"
#include "robots/teleop/make_teleop.h"

namespace {
constexpr int kExitBadInput = 2;
constexpr int kExitFailure = 1;
}  // namespace

int main(int argc, char** argv) {
  // The registries of parts are built first: a name two parts claim fails here, before any
  // command runs.
  gnm::driverRegistry();
  gnm::controllerRegistry();
  gnm::teleopRegistry();
  gnm::sim::worldStyleRegistry();

  CLI::App app{
      "gnm: deploy a General Navigation Model on any robot.\n"
      "Record a topological map by teleoperation, prune and link it with the model's temporal\n"
      "distances, plan with Dijkstra, and drive a robot (or the built-in simulator) to a goal "
      "image."};
  app.set_version_flag("--version", std::string("gnm ") + GNM_VERSION);
  app.require_subcommand(1);
  bool verbose = false;
  bool quiet = false;
  app.add_flag("-v,--verbose", verbose, "Show debug messages");
  app.add_flag("-q,--quiet", quiet, "Show errors only");

  gnm::cli::CommandContext ctx;
  gnm::cli::registerRobotsCommands(app, ctx);
  gnm::cli::registerSimCommands(app, ctx);
  gnm::cli::registerMapCommands(app, ctx);
  gnm::cli::registerPlanCommands(app, ctx);
  gnm::cli::registerModelCommands(app, ctx);
  gnm::cli::registerDatasetCommands(app, ctx);
  gnm::cli::registerNavigateCommands(app, ctx);
  gnm::cli::registerMissionCommands(app, ctx);
  gnm::cli::registerRunCommands(app, ctx);
  gnm::cli::registerEvalCommands(app, ctx);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitBadInput;
  }
  gnm::setupLogging(quiet     ? gnm::Verbosity::kQuiet
                    : verbose ? gnm::Verbosity::kVerbose
                              : gnm::Verbosity::kNormal);
  if (!ctx.run) return 0;
  try {
    return ctx.run();
  } catch (const gnm::GoalRefused& e) {
    std::cerr << "gnm: refused: " << e.what() << "\n";
    return kExitFailure;
  } catch (const gnm::InputError& e) {
    std::cerr << "gnm: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "gnm: failed: " << e.what() << "\n";
    return kExitFailure;
  }
}
