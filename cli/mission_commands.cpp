// gnm mission check|run: validate and run mission files (policy/mission.h).
#include <unistd.h>

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iomanip>

#include "app/interrupt_scope.h"
#include "app/mission_session.h"
#include "app/run_folder.h"
#include "app/run_status.h"
#include "cli/command_context.h"
#include "cli/command_options.h"
#include "cli/run_printer.h"
#include "core/errors.h"
#include "core/json_writer.h"
#include "core/text.h"
#include "policy/mission.h"
#include "policy/mission_runner.h"
#include "robots/robot_factory.h"
#include "robots/sim/ground_truth.h"

namespace gnm::cli {
namespace {
namespace fs = std::filesystem;

void describeSteps(std::ostream& out, const std::vector<MissionStep>& steps, int indent) {
  for (const auto& s : steps) {
    out << std::string(indent, ' ') << s.label << ": ";
    if (s.kind == MissionStep::Kind::kGo) {
      out << "go " << GoalSpec::kindName(s.goal.kind) << " " << s.goal.value << ", limit "
          << s.time_limit << " s, on failure " << toString(s.on_failure);
      if (s.on_failure == MissionStep::OnFailure::kRetry) out << " " << s.retries;
      out << "\n";
    } else if (s.kind == MissionStep::Kind::kWait) {
      out << "wait " << s.seconds << " s\n";
    } else {
      out << "repeat " << s.times << " times:\n";
      describeSteps(out, s.steps, indent + 2);
    }
  }
}

int runMission(CommandContext& ctx, const std::string& path, const std::string& log_arg, bool json,
               bool realtime) {
  app::LoadedMission l = app::loadMission(path, realtime);
  const Mission& m = l.mission;
  const bool simulated = !m.world.empty();
  std::unique_ptr<Robot> robot_ptr =
      simulated ? std::move(l.sim_robot) : makeRobot(l.robot, nullptr);
  Robot& robot = *robot_ptr;
  const std::string log_dir = !log_arg.empty() ? log_arg
                              : !m.log.empty() ? m.log
                                               : app::newRunFolderName("mission");
  if (fs::exists(log_dir) && !(fs::is_directory(log_dir) && fs::is_empty(log_dir)))
    throw InputError(log_dir + ": the mission log folder already exists and is not empty");
  fs::create_directories(log_dir);
  fs::copy_file(m.file, fs::path(log_dir) / "mission.yaml");

  const app::InterruptScope interrupt;
  NavigationRunOptions ro;
  ro.interrupt = &interrupt.flag();
  if (const GroundTruth* gt = groundTruthOf(robot))  // scoring and drawing only
    ro.annotate = [gt](RunLogStep& s) { s.true_pose = gt->truePose(); };
  RunPrinter printer(ctx, json);
  ro.on_step = [&](const RunLogStep& s, const NavigatorStep&) { printer.step(s); };
  ro.on_event = [&](const RunLogEvent& e) { printer.event(e); };
  auto make_log = [&](const std::string& name, const GoalSpec& goal, const ResolvedGoal& resolved) {
    RunLogMeta meta = app::navigationLogMeta(l.robot, m.map, m.model, goal, resolved.node);
    if (simulated) meta.world = m.world;
    if (!json) std::fprintf(stderr, "%s: %s\n", name.c_str(), resolved.describe.c_str());
    return std::make_unique<RunLog>(fs::path(log_dir) / name, meta);
  };
  auto on_step = [&](const MissionStepResult& r) {
    printer.clear();
    if (json) {
      JsonWriter j;
      j.beginObject().field("event", "step").field("step", r.label).field("what", r.what);
      j.field("ok", r.ok).field("skipped", r.skipped).field("attempts", r.attempts);
      j.field("outcome", r.outcome).field("reason", r.reason).field("duration", r.duration);
      j.field("log", r.log).endObject();
      ctx.out << j.str() << "\n" << std::flush;
    } else {
      ctx.out << r.label << " " << r.what << ": "
              << (r.ok        ? "ok"
                  : r.skipped ? "FAILED, skipped"
                              : "FAILED")
              << " (" << r.outcome << ", " << r.attempts << " attempt"
              << (r.attempts == 1 ? "" : "s") << ", " << std::fixed << std::setprecision(1)
              << r.duration << " s)\n"
              << std::flush;
    }
  };
  MissionRunner runner(m, *l.setup, robot, ro, make_log, on_step);

  robot.start();
  const MissionResult result = runner.run();  // stops the robot on every exit
  if (json) {
    JsonWriter j;
    j.beginObject().field("event", "result").field("mission", m.file);
    j.field("completed", result.completed).field("aborted", result.aborted);
    j.field("reason", result.reason).field("steps", static_cast<long long>(result.steps.size()));
    j.field("log", log_dir).endObject();
    ctx.out << j.str() << "\n";
  } else {
    ctx.out << "mission " << m.file << ": " << (result.completed ? "completed" : "not completed")
            << " (" << result.reason << "); logs in " << log_dir << "\n";
  }
  return result.completed ? 0 : 1;
}

// A path the system refuses (too long, a file where a folder should be, no permission) is bad
// input: exit 2 with one line, not an internal failure.
template <typename F>
int pathErrorsAreBadInput(F&& run) {
  try {
    return run();
  } catch (const fs::filesystem_error& e) {
    throw InputError(excerpt(e.path1().string()) + ": " + e.code().message());
  }
}

}  // namespace

void registerMissionCommands(CLI::App& app, CommandContext& ctx) {
  auto* mission = addCommandGroup(app, "mission", "Check and run mission files (YAML)");
  {
    auto* cmd = mission->add_subcommand(
        "check", "Validate a mission completely (files, keys, goals in the map) without moving");
    auto path = std::make_shared<std::string>();
    cmd->add_option("mission", *path, "The mission file")->required();
    cmd->callback([&ctx, path] {
      ctx.run = [&ctx, path] {
        return pathErrorsAreBadInput([&] {
          app::LoadedMission l = app::loadMission(*path);
          ctx.out << *path << ": ok: robot " << l.robot.name << ", map " << l.mission.map << " ("
                  << l.setup->map().nodeCount() << " nodes), " << l.mission.goCount() << " go steps"
                  << (l.mission.world.empty() ? "" : ", simulated in " + l.mission.world) << "\n";
          if (l.sim.start) {
            char pose[96];
            std::snprintf(pose, sizeof pose, "(%.2f, %.2f, %.2f)", l.sim.start->x(),
                          l.sim.start->y(), l.sim.start->yaw());
            ctx.out << "  start: " << pose << " in the world, "
                    << (l.start_node
                            ? "near node " + std::to_string(*l.start_node) + " (the teach start)"
                            : std::string("from sim.start"))
                    << "\n";
          }
          describeSteps(ctx.out, l.mission.steps, 2);
          return 0;
        });
      };
    });
  }
  {
    auto* cmd = mission->add_subcommand(
        "run",
        "Run a mission: validated completely first; exit 0 when every step succeeded, 1 when "
        "not (Ctrl-C stops the robot, writes the logs, exits)");
    auto path = std::make_shared<std::string>();
    auto log = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    auto realtime = std::make_shared<bool>(false);
    cmd->add_option("mission", *path, "The mission file")->required();
    cmd->add_option("--log", *log,
                    "Folder for the mission's run logs (default: the mission's log:, else "
                    "gnm-runs/mission-TIME)");
    cmd->add_flag("--json", *json, "JSON events on stdout, one a line");
    cmd->add_flag("--realtime", *realtime, "Pace the simulator to the wall clock");
    cmd->callback([&ctx, path, log, json, realtime] {
      ctx.run = [&ctx, path, log, json, realtime] {
        return pathErrorsAreBadInput(
            [&] { return runMission(ctx, *path, *log, *json, *realtime); });
      };
    });
  }
}

}  // namespace gnm::cli
