// gnm navigate goal: drive a robot (or the simulator) over a recorded map to a goal node, name or
// image, with a live status line, --json events and a run log.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iomanip>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <sstream>

#include "app/goal_navigation.h"
#include "app/interrupt_scope.h"
#include "app/robot_from_flags.h"
#include "app/run_folder.h"
#include "app/run_status.h"
#include "cli/command_context.h"
#include "cli/command_options.h"
#include "cli/demo_mission.h"
#include "cli/run_printer.h"
#include "cli/self_process.h"
#include "core/errors.h"
#include "core/json_writer.h"
#include "eval/episode.h"
#include "policy/navigator_config.h"
#include "policy/navigator_run.h"
#include "policy/navigator_setup.h"
#include "policy/run_log.h"
#include "robots/robot_catalog.h"
#include "robots/robot_factory.h"
#include "robots/sim/ground_truth.h"
#include "robots/sim/sim_options.h"
#include "robots/sim/world.h"
#include "robots/sim/world_generator.h"

namespace gnm::cli {
namespace {
namespace fs = std::filesystem;

struct NavigateArgs {
  RobotOptions drive;
  std::string map, node, name, image, model, log, navigator;
  double time_limit = 300;
  // Unset: the navigator file's (or NavigatorOptions' defaults).
  std::optional<double> close_threshold, goal_threshold, taught_weight;
  int lost_steps = 8;
  bool json = false, log_frames = false, allow_collisions = false;
};

int navigate(CommandContext& ctx, const NavigateArgs& o) {
  const int goals = !o.node.empty() + !o.name.empty() + !o.image.empty();
  if (goals != 1) throw InputError("give exactly one goal: --node N, --name NAME or --image G.png");
  if (o.time_limit < 0) throw InputError("--time-limit: expected seconds >= 0 (0: no limit)");
  if (!(o.close_threshold.value_or(1) > 0) || !(o.goal_threshold.value_or(1) > 0))
    throw InputError("--close-threshold/--goal-threshold: expected a number of steps > 0");
  if (o.lost_steps < 1) throw InputError("--lost-steps: expected a number >= 1");
  if (!(o.taught_weight.value_or(0) >= 0 && o.taught_weight.value_or(0) <= 1))
    throw InputError("--taught-weight: expected a share in [0, 1]");
  const RobotOptions& d = o.drive;
  app::GoalNavigationRequest request;
  request.robot = d.robot;
  request.flags = {d.world, d.start, d.seed, d.realtime};
  app::checkRobotFlags(request.flags);  // before the navigator file loads
  request.map = o.map;
  request.model = o.model;
  request.goal.kind = !o.node.empty()   ? GoalSpec::Kind::kNode
                      : !o.name.empty() ? GoalSpec::Kind::kName
                                        : GoalSpec::Kind::kImage;
  request.goal.value = !o.node.empty() ? o.node : !o.name.empty() ? o.name : o.image;
  request.navigator = o.navigator.empty() ? NavigatorOptions{} : loadNavigatorOptions(o.navigator);
  if (o.close_threshold) request.navigator.close_threshold = *o.close_threshold;
  if (o.goal_threshold) request.navigator.goal_threshold = *o.goal_threshold;
  if (o.taught_weight) request.navigator.taught_path_weight = *o.taught_weight;
  request.safety.time_limit = o.time_limit;
  request.safety.lost_steps = o.lost_steps;
  request.safety.stop_on_collision = !o.allow_collisions;
  request.log_frames = o.log_frames;
  request.log_dir = o.log;
  app::GoalNavigation navigation(request);

  const std::string& goal = navigation.goal().describe;
  const std::string& log_dir = navigation.logDir();
  if (!o.json)
    std::fprintf(stderr, "navigating %s to %s over %s (%zu nodes); log %s\n",
                 navigation.robot().name.c_str(), goal.c_str(), o.map.c_str(),
                 navigation.setup().map().nodeCount(), log_dir.c_str());
  RunPrinter printer(ctx, o.json);
  const app::InterruptScope interrupt;
  NavigationRunOptions hooks;
  hooks.on_step = [&](const RunLogStep& s, const NavigatorStep&) { printer.step(s); };
  hooks.on_event = [&](const RunLogEvent& e) { printer.event(e); };
  hooks.interrupt = &interrupt.flag();
  const NavigationResult result = navigation.run(hooks);
  printer.clear();
  if (o.json) {
    ctx.out << app::resultJsonLine(result, goal, log_dir) << "\n";
  } else {
    ctx.out << (result.reached() ? "reached " : "did not reach ") << goal << ": "
            << toString(result.outcome) << " (" << result.reason << ") after " << std::fixed
            << std::setprecision(1) << result.duration << " s, " << result.steps << " steps; log "
            << log_dir << "\n";
  }
  return result.reached() ? 0 : 1;
}

// ---- gnm demo: the whole loop in the simulator on shipped defaults

struct DemoArgs {
  std::string out, model;
  std::uint64_t seed = 3;
  double length = 6.0;
  double time_limit = 180;
  bool json = false;
  bool mission = false;  // the patrol instead (cli/demo_mission.h)
};

// Metres from the goal pose (ground truth) within which the demo counts a success.
constexpr double kDemoSuccessRadius = 1.0;
// Routes tried until the scripted teach traversal is clean.
constexpr int kDemoRouteAttempts = 10;

std::string shippedModel() { return std::string(GNM_SOURCE_DIR) + "/examples/models/gnm_sim.yaml"; }

int demo(CommandContext& ctx, const DemoArgs& a) {
  const std::string model_path = a.model.empty() ? shippedModel() : a.model;
  if (!fs::exists(model_path))
    throw InputError(model_path +
                     ": no model there; the shipped model (examples/models/gnm_sim.yaml) "
                     "has not landed yet: train one (scripts/train.py) or give --model M.yaml");
  const fs::path out = a.out.empty() ? fs::path(app::newRunFolderName("demo")) : fs::path(a.out);
  if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out)))
    throw InputError(out.string() + ": exists and is not empty; give a new --out DIR");
  fs::create_directories(out);
  const fs::path log = out / "demo.log";
  auto say = [&](const std::string& s) {
    if (!a.json) std::fprintf(stderr, "demo: %s\n", s.c_str());
  };
  const RobotConfig robot = RobotCatalog().load("locobot");
  auto model = GnmModel::load(model_path);

  say("world: an office, seed " + std::to_string(a.seed));
  sim::GeneratorOptions g;
  g.style = "office";
  g.seed = a.seed;
  g.width = 12;
  g.depth = 10;
  auto world = std::make_shared<const sim::World>(sim::generateWorld(g));
  world->save((out / "world.ot").string());

  // The teach traversal: the first route the scripted LoCoBot drives without touching anything.
  say("route and record: the LoCoBot drives a scripted route of about " +
      std::to_string(int(a.length)) + " m (the teach traversal)");
  eval::RouteSpec rs;
  rs.length = a.length;
  rs.seed = a.seed;
  std::optional<eval::TeachRun> teach;
  std::string why = "no route found";
  for (int k = 0; k < kDemoRouteAttempts && !teach; ++k) {
    const auto path = eval::planTeachRoute(*world, robot, rs, 0, k, &why);
    if (!path) continue;
    const fs::path teach_dir = out / ("teach" + std::to_string(k));
    eval::TeachRun t = eval::recordTeach(world, robot, *path, teach_dir, a.seed);
    if (t.completed) {
      path->save((out / "route.yaml").string());
      teach = std::move(t);
    } else {
      why = "the teach traversal " + t.outcome + " with " + std::to_string(t.collisions) +
            " collisions";
      fs::remove_all(teach_dir);
    }
  }
  if (!teach) throw std::runtime_error("demo: no usable teach route in the world: " + why);
  say("prune and link with " + model_path);
  const eval::MapBuild mb = eval::buildGnmMap(teach->map_dir, out / "map", *model);
  say(std::to_string(mb.nodes_before) + " nodes recorded, " + std::to_string(mb.nodes_after) +
      " after pruning, " + std::to_string(mb.links) + " linked edges");
  fs::copy_file(teach->goal_image, out / "goal.png");

  say("navigate: from the route's start to the goal image");
  eval::EpisodeSpec e;
  e.id = "demo";
  e.world = world;
  e.world_file = fs::absolute(out / "world.ot").string();
  e.robot = robot;
  e.start_noise = {0.0, 0.0};
  e.limits.time_factor = 0;
  e.limits.min_time = a.time_limit;
  e.success_radius = kDemoSuccessRadius;
  e.map_dir = out / "map";
  e.run_dir = out / "run";
  e.seed = a.seed;
  RunPrinter printer(ctx, a.json);
  e.on_step = [&](const RunLogStep& s, const NavigatorStep&) { printer.step(s); };
  e.on_event = [&](const RunLogEvent& ev) { printer.event(ev); };
  const eval::EpisodeResult r = eval::runEpisode(e, eval::repeatTask(*teach, e.limits), *model);
  printer.clear();
  runSelf({"run", "show", e.run_dir.string(), "--out", (out / "run.png").string()}, log,
          "drawing the run");
  if (a.json) {
    JsonWriter j;
    j.beginObject().field("event", "demo").field("success", r.success);
    j.field("navigator_reached", r.reached).field("outcome", r.outcome);
    j.field("final_distance_m", r.final_distance).field("progress", r.progress);
    j.field("success_radius_m", kDemoSuccessRadius).field("out", out.string()).endObject();
    ctx.out << j.str() << "\n";
  } else {
    ctx.out << "demo: "
            << (r.success   ? "SUCCESS, the robot got to the goal"
                : r.reached ? "FAILED: the navigator stopped, but not at the goal"
                            : "FAILED: the robot did not get to the goal (" + r.outcome + ")");
    ctx.out << std::fixed << std::setprecision(2) << " (ended " << r.final_distance
            << " m from the goal pose; success within " << kDemoSuccessRadius << " m; progress "
            << r.progress << ")";
    ctx.out << "\n  picture " << (out / "run.png").string() << "\n  files   " << out.string()
            << " (world.ot, route.yaml, teach*/ the chain map, map/, goal.png, run/, demo.log)\n";
  }
  return r.success ? 0 : 1;
}
}  // namespace

void registerNavigateCommands(CLI::App& app, CommandContext& ctx) {
  auto* nav = addCommandGroup(app, "navigate", "Drive a robot over a recorded map to a goal");
  auto o = std::make_shared<NavigateArgs>();
  auto* cmd = nav->add_subcommand(
      "goal",
      "Navigate to a goal node, name or image; exit 0 when reached, 1 when not (Ctrl-C stops "
      "the robot, writes the log, exits)");
  cmd->add_option("--map", o->map, "The map directory")->required();
  addRobotOptions(cmd, o->drive);
  auto* node = cmd->add_option("--node", o->node, "Goal: a node id");
  auto* name = cmd->add_option("--name", o->name, "Goal: a node name");
  auto* image = cmd->add_option("--image", o->image, "Goal: an image (localised in the map)");
  node->excludes(name)->excludes(image);
  name->excludes(image);
  addModelOption(cmd, o->model)->required();
  cmd->add_option("--time-limit", o->time_limit, "Seconds of robot time before giving up (0: none)")
      ->capture_default_str();
  cmd->add_option("--navigator", o->navigator,
                  "Navigator options file (gnm-navigator/1; every key and its default: "
                  "examples/navigator/default.yaml); the three flags below override it");
  cmd->add_option("--close-threshold", o->close_threshold,
                  "Pass a subgoal predicted nearer than this many steps (default 3)");
  cmd->add_option("--goal-threshold", o->goal_threshold,
                  "Near the goal (the arrival check starts) under this many steps (default 3)");
  cmd->add_option("--taught-weight", o->taught_weight,
                  "Share of the waypoints from the taught path (the map's recorded odometry, "
                  "replayed); the rest from the GNM. 0: the GNM's waypoints alone (default 1)");
  cmd->add_option("--lost-steps", o->lost_steps, "Steps lost before the recovery motion starts")
      ->capture_default_str();
  cmd->add_flag("--allow-collisions", o->allow_collisions,
                "Keep going after a collision event (default: stop the run)");
  addJsonFlag(cmd, o->json, "JSON events on stdout, one a line, then the result");
  cmd->add_option("--log", o->log,
                  "Run log directory (new or empty; default gnm-runs/navigate-TIME)");
  cmd->add_flag("--log-frames", o->log_frames, "Also save every camera frame into the log");
  cmd->callback([&ctx, o] { ctx.run = [&ctx, o] { return navigate(ctx, *o); }; });

  // gnm demo
  auto d = std::make_shared<DemoArgs>();
  auto* demo_cmd = app.add_subcommand(
      "demo",
      "The whole loop in the simulator on shipped defaults: world, scripted LoCoBot recording, "
      "prune + link, navigation to the goal image, result and picture; exit 0 when it got there");
  demo_cmd->add_option("--out", d->out, "Folder for everything (new; default gnm-runs/demo-TIME)");
  demo_cmd->add_option("--model", d->model,
                       "Model bundle (default: the shipped examples/models/gnm_sim.yaml)");
  auto* seed = demo_cmd->add_option("--seed", d->seed,
                                    "World and route seed (with --mission: the simulator's seed, "
                                    "default the mission's)");
  seed->capture_default_str();
  auto* length = demo_cmd->add_option("--length", d->length, "Route length (m)");
  length->capture_default_str();
  auto* limit = demo_cmd->add_option(
      "--time-limit", d->time_limit,
      "Navigation time limit (robot seconds; with --mission: every go step's, default the "
      "mission's)");
  limit->capture_default_str();
  demo_cmd->add_flag("--json", d->json, "JSON events on stdout");
  auto* mission = demo_cmd->add_flag(
      "--mission", d->mission,
      "The patrol instead (examples/missions/office_patrol.yaml): its world and map built as its "
      "header does, the mission run step by step, every go step's path in patrol.png; exit 0 "
      "when it completed");
  mission->excludes(length);
  demo_cmd->callback([&ctx, d, seed, limit] {
    ctx.run = [&ctx, d, seed, limit] {
      if (!d->mission) return demo(ctx, *d);
      DemoMissionArgs m;
      m.out = d->out.empty() ? app::newRunFolderName("demo-mission") : d->out;
      m.model = d->model.empty() ? shippedModel() : d->model;
      if (seed->count()) m.seed = d->seed;
      if (limit->count()) m.time_limit = d->time_limit;
      m.json = d->json;
      return demoMission(ctx, m);
    };
  });
}

}  // namespace gnm::cli
