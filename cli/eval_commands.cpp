// gnm eval SUITE.yaml: closed-loop scores over worlds x robots x routes x degradations x methods,
// printed as the paper's table and written as JSON with a run log per episode.
#include <unistd.h>

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <sstream>

#include "app/run_folder.h"
#include "cli/command_context.h"
#include "core/errors.h"
#include "eval/evaluation.h"
#include "eval/suite.h"

namespace gnm::cli {
namespace {
namespace fs = std::filesystem;

struct EvalArgs {
  std::string suite, out, filters;
  std::vector<std::string> compare;
  bool json = false;
};

std::vector<std::string> splitCommas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, ','))
    if (!part.empty()) out.push_back(part);
  return out;
}

int runEval(CommandContext& ctx, const EvalArgs& a) {
  if (!a.compare.empty()) {
    if (!a.suite.empty()) throw InputError("--compare takes two results files and no suite");
    for (const std::string& f : a.compare)
      if (!fs::is_regular_file(f)) throw InputError("--compare " + f + ": no such file");
    ctx.out << eval::compareResults(a.compare[0], a.compare[1]);
    return 0;
  }
  if (a.suite.empty())
    throw InputError("eval: a suite file (SUITE.yaml) or --compare A.json B.json");
  const eval::Suite suite = eval::Suite::load(a.suite);  // everything checked before anything runs
  eval::EvalOptions o;
  o.out = a.out.empty() ? app::newRunFolderName("eval") : a.out;
  o.filters = splitCommas(a.filters);
  if (fs::exists(o.out) && !fs::is_directory(o.out))
    throw InputError("--out " + o.out.string() + ": exists and is not a folder");
  const bool tty = isatty(STDERR_FILENO);
  o.on_start = [&](const std::string& id, std::size_t done, std::size_t total) {
    if (tty) std::fprintf(stderr, "\r\x1b[Keval [%zu/%zu] %s ...", done + 1, total, id.c_str());
  };
  o.on_episode = [&](const eval::EpisodeRecord& e, std::size_t done, std::size_t total) {
    char line[256];
    if (e.ran)
      std::snprintf(line, sizeof line, "[%zu/%zu] %s: %s, %s, %.2f m from the goal, progress %.2f",
                    done, total, e.id.c_str(), e.result.success ? "success" : "failure",
                    e.result.outcome.c_str(), e.result.final_distance, e.result.progress);
    else
      std::snprintf(line, sizeof line, "[%zu/%zu] %s: skipped (%s)", done, total, e.id.c_str(),
                    e.skipped.c_str());
    std::fprintf(stderr, "%s%s\n", tty ? "\r\x1b[K" : "", line);
  };
  const eval::EvalReport report = eval::runSuite(suite, o);
  if (report.episodes.empty())
    throw InputError("--episodes-filter '" + a.filters + "': no episode of " + a.suite +
                     " matches");
  if (a.json) {
    ctx.out << report.json() << "\n";
  } else {
    ctx.out << report.table();
    char tail[160];
    std::snprintf(tail, sizeof tail, "%zu episodes in %.0f s; results %s\n", report.episodes.size(),
                  report.wall_seconds, (o.out / "results.json").string().c_str());
    ctx.out << tail;
  }
  return 0;
}
}  // namespace

void registerEvalCommands(CLI::App& app, CommandContext& ctx) {
  auto a = std::make_shared<EvalArgs>();
  auto* cmd = app.add_subcommand(
      "eval",
      "Closed-loop evaluation: for each world, robot, scenario (repeat, cross, anywhere, absent, "
      "long), degradation and method of a suite (gnm-eval/2 or /1, see examples/eval/), record "
      "the teach traversals into one map, prune and link it, navigate to each goal photo and "
      "score it; prints a table per scenario (success, SPL, false arrivals, collisions per "
      "100 m) and writes results.json (exit 0 when it ran, 2 on bad input)");
  cmd->add_option("suite", a->suite, "The suite file (YAML)");
  cmd->add_option("--compare", a->compare,
                  "Print the per-cell differences of two results files (A.json B.json) instead")
      ->expected(2);
  cmd->add_option("--out", a->out,
                  "Folder for results.json and the run logs (default gnm-runs/eval-TIME)");
  cmd->add_option(
      "--episodes-filter", a->filters,
      "Only episodes whose id (world/robot/scenario/rK.gJ/degradation/method) matches one of "
      "these "
      "comma-separated patterns (fnmatch; no '*' means a substring)");
  cmd->add_flag("--json", a->json, "Print the results as JSON instead of the table");
  cmd->callback([&ctx, a] { ctx.run = [&ctx, a] { return runEval(ctx, *a); }; });
}

}  // namespace gnm::cli
