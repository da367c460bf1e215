// gnm map record: a teleoperated traversal into a map, on a robot or in the simulator.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iomanip>

#include "app/interrupt_scope.h"
#include "app/robot_from_flags.h"
#include "app/teleop_drive.h"
#include "cli/command_options.h"
#include "cli/map_commands.h"
#include "core/errors.h"
#include "mapping/map_store.h"
#include "mapping/recorder.h"
#include "robots/robot_catalog.h"
#include "robots/sim/ground_truth.h"
#include "robots/teleop/make_teleop.h"
#include "robots/teleop/teleop_path.h"

namespace gnm::cli {
namespace {

// ---- gnm map record

struct RecordArgs {
  RobotOptions drive;
  std::string teleop = "keyboard", out, model;
  std::optional<double> dt, max_gap;
  double duration = 0;
  bool append = false;
};

// The robot loop of a recording: frames from a Robot, commands from a TeleopSource, nodes from
// the Recorder. Lives here because mapping/ may not know robots/.
int recordMap(CommandContext& ctx, const RecordArgs& o) {
  const RobotConfig robot = RobotCatalog().load(o.drive.robot);
  RecorderOptions ropt;
  ropt.max_gap = o.max_gap;
  ropt.dt = o.dt;
  if (!ropt.dt && !ropt.max_gap) ropt.dt = 1.0;
  std::unique_ptr<GnmModel> gnm;
  if (!o.model.empty()) gnm = loadMapModel(o.model);
  const bool human = o.teleop == "keyboard" || o.teleop.rfind("joystick", 0) == 0;
  const RobotOptions& d = o.drive;
  const app::RobotFlags flags{d.world, d.start, d.seed,
                              human || d.realtime ? std::optional<bool>(true) : std::nullopt};
  std::optional<Pose2> path_start;
  if (!d.world.empty() && d.start.empty() && o.teleop.rfind("path:", 0) == 0)
    path_start = TeleopPath::load(o.teleop.substr(5)).start;
  app::OpenedRobot opened = app::openRobot(robot, flags, path_start);
  Robot& r = *opened.robot;
  // Where the simulator placed the robot, kept with the traversal for simulated missions.
  if (const GroundTruth* gt = groundTruthOf(r)) ropt.world_start = gt->truePose();
  std::optional<MapStore> store;
  if (o.append) {
    if (!MapStore::exists(o.out))
      throw InputError(o.out + ": no map to append to (drop --append to make a new one)");
    store.emplace(MapStore::open(o.out, MapStore::Access::kWrite));
    store->requireWritable();
  } else {
    store.emplace(MapStore::create(o.out, robot.name, gnm ? gnm->name() : ""));
  }
  Recorder recorder(*store, robot.name, robot.frame_rate, ropt, gnm.get());

  const app::InterruptScope interrupt;
  r.start();
  auto teleop = makeTeleop(o.teleop, r);
  const bool tty = isatty(STDERR_FILENO);
  const auto wall0 = std::chrono::steady_clock::now();
  std::size_t last_reported = 0;
  app::TeleopDriveHooks hooks;
  hooks.before_frame = [&]() -> std::optional<std::string> {
    if (interrupt.requested()) return "interrupted (Ctrl-C)";
    return std::nullopt;
  };
  hooks.on_events = [](const std::vector<RobotEvent>& events) {
    for (const auto& e : events)
      if (e.kind != RobotEvent::Kind::kInfo) spdlog::warn("t {:.2f} s: {}", e.stamp, e.message);
  };
  hooks.on_frame = [&](const Frame&) -> std::optional<std::string> {
    if (o.duration > 0 && recorder.status().elapsed >= o.duration)
      return "the duration was reached";
    return std::nullopt;
  };
  hooks.after_command = [&](const Frame& frame) {
    recorder.addFrame(frame);
    const RecordStatus& st = recorder.status();
    if (tty) {
      std::fprintf(stderr,
                   "\r\x1b[Krecording %s: traversal %d, %zu nodes, %zu frames, %.1f s, gap %.2f %s",
                   o.out.c_str(), st.traversal, st.nodes, st.frames, st.elapsed, st.gap,
                   gnm && ropt.max_gap ? "steps" : "s");
    } else if (st.nodes != last_reported && st.nodes % 25 == 0) {
      std::fprintf(stderr, "recording %s: traversal %d, %zu nodes, %.1f s\n", o.out.c_str(),
                   st.traversal, st.nodes, st.elapsed);
    }
    last_reported = st.nodes;
  };
  std::string why;
  try {
    why = app::driveByTeleop(r, *teleop, hooks);
  } catch (...) {
    // The robot first; then save the last frame if we can, but the error the user sees is the
    // first one (a full disk, a dead robot), never one thrown while finishing.
    r.stop();
    try {
      recorder.finish();
    } catch (const std::exception& e) {
      spdlog::warn("the last frame was not saved: {}", e.what());
    }
    throw;
  }
  // Ctrl-C stops the robot first, then saves, then exits.
  r.stop();
  teleop.reset();  // restores the terminal before printing
  recorder.finish();
  if (tty) std::fprintf(stderr, "\r\x1b[K");
  const RecordStatus& st = recorder.status();
  ctx.out << "recorded traversal " << st.traversal << " of " << o.out << ": " << st.nodes
          << " nodes from " << st.frames << " frames over " << std::fixed << std::setprecision(1)
          << st.elapsed << " s of robot time (" << secondsSince(wall0) << " s wall); " << why
          << "\n";
  return 0;
}

}  // namespace

// gnm map record
void addRecordCommand(CLI::App* map, CommandContext& ctx) {
  auto o = std::make_shared<RecordArgs>();
  auto* cmd = map->add_subcommand(
      "record", "Record a teleoperated traversal into a map (Ctrl-C stops the robot and saves)");
  addRobotOptions(cmd, o->drive);
  cmd->add_option("--teleop", o->teleop, "keyboard | joystick[:DEVICE] | path:FILE")
      ->capture_default_str();
  cmd->add_option("--out", o->out, "The map directory (new, or existing with --append)")
      ->required();
  cmd->add_option("--dt", o->dt,
                  "A node every this many seconds of robot time (default 1 without --max-gap)");
  auto* model = cmd->add_option(
      "--model", o->model, "Model bundle (NAME.yaml): temporal edges get its predicted distance");
  cmd->add_option("--max-gap", o->max_gap,
                  "With --model: a node when the predicted distance from the last node exceeds "
                  "this many steps")
      ->needs(model);
  cmd->add_flag("--append", o->append, "Add a new traversal to an existing map");
  cmd->add_option("--duration", o->duration, "Stop after this many seconds of robot time");
  cmd->callback([&ctx, o] { ctx.run = [&ctx, o] { return recordMap(ctx, *o); }; });
}

}  // namespace gnm::cli
