#include "eval/episode.h"

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "app/map_building.h"
#include "app/run_status.h"
#include "app/teleop_drive.h"
#include "core/errors.h"
#include "mapping/linker.h"
#include "mapping/map_store.h"
#include "mapping/node_embeddings.h"
#include "mapping/node_images.h"
#include "mapping/pruner.h"
#include "mapping/recorder.h"
#include "policy/link_pose.h"
#include "policy/navigator_run.h"
#include "policy/navigator_setup.h"
#include "policy/run_log.h"
#include "policy/view_place_check.h"
#include "robots/robot_factory.h"
#include "robots/sim/ground_truth.h"
#include "robots/sim/rng.h"
#include "robots/sim/route_planner.h"
#include "robots/sim/sim_options.h"
#include "robots/sim/start_noise.h"
#include "robots/teleop/path_teleop.h"

namespace gnm::eval {
namespace fs = std::filesystem;

namespace {
// Seconds of robot time without a camera frame before a teach traversal is abandoned.
constexpr double kNoFrameLimit = 5.0;
}  // namespace

std::optional<TeleopPath> planTeachRoute(const sim::World& world, const RobotConfig& robot,
                                         const RouteSpec& spec, int index, int attempt,
                                         std::string* why) {
  sim::RouteRequest req;
  req.length = spec.length;
  req.seed = spec.seed + 100 * static_cast<std::uint64_t>(index) + attempt;
  req.margin = spec.margin;
  try {
    const sim::RoutePlanner planner(world, robot);
    const sim::Route route = planner.plan(req);
    TeleopPath path;
    path.robot = robot.name;
    path.start = route.start;
    path.lookahead = kTeachLookahead;
    path.waypoints = route.waypoints;
    return path;
  } catch (const std::runtime_error& e) {
    if (why) *why = e.what();
    return std::nullopt;
  }
}

TeachRun recordTeach(std::shared_ptr<const sim::World> world, const RobotConfig& robot,
                     const TeleopPath& path, const fs::path& map_dir, std::uint64_t seed,
                     bool append) {
  TeachRun t;
  t.path = path;
  t.map_dir = map_dir;
  sim::SimOptions so;
  so.world = std::move(world);
  so.seed = seed;
  so.start = path.start;
  auto robot_ptr = makeRobot(robot, &so);
  Robot& r = *robot_ptr;
  const GroundTruth& gt = *groundTruthOf(r);
  {
    MapStore store = append ? MapStore::open(map_dir, MapStore::Access::kWrite)
                            : MapStore::create(map_dir, robot.name);
    RecorderOptions ropt;
    ropt.dt = 1.0;
    ropt.world_start = gt.truePose();
    Recorder recorder(store, robot.name, robot.frame_rate, ropt);
    PathTeleop teleop(path, robot, [&gt] { return gt.truePose(); });
    r.start();
    std::optional<Frame> last;
    app::TeleopDriveHooks hooks;
    hooks.no_frame_limit = kNoFrameLimit;
    hooks.after_command = [&](const Frame& frame) {
      // The frame was taken at the pose before this command moved the base.
      const Pose2 taken_at = gt.truePose();
      if (recorder.addFrame(frame))
        t.node_log.push_back({*recorder.status().last_node, taken_at, frame.image.clone()});
      if (t.route.empty()) t.start = taken_at;
      t.goal = taken_at;
      t.route.push_back(t.goal.translation());
      last = frame;
    };
    try {
      app::driveByTeleop(r, teleop, hooks);
    } catch (...) {
      r.stop();
      throw;
    }
    r.stop();
    const std::optional<NodeId> before_finish = recorder.status().last_node;
    recorder.finish();
    if (last && recorder.status().last_node && recorder.status().last_node != before_finish)
      t.node_log.push_back({*recorder.status().last_node, t.goal, last->image.clone()});
    t.traversal = recorder.status().traversal;
    t.outcome = teleop.outcomeName();
    t.collisions = gt.collisionCount();
    t.completed = teleop.outcome() == PathTeleop::Outcome::kReached && t.collisions == 0;
    t.duration = recorder.status().elapsed;
    if (!last) throw std::runtime_error("teach traversal: the robot gave no camera frame");
    t.goal_image = map_dir / ("goal" + std::to_string(t.traversal) + ".png");
    cv::imwrite(t.goal_image.string(), last->image);
  }
  const TopoMap map = MapStore::open(map_dir).load();
  const auto chain = map.traversalNodes(t.traversal);
  t.first_node = chain.front();
  t.last_node = chain.back();
  t.nodes = chain.size();
  return t;
}

MapBuild buildGnmMap(const fs::path& chain_dir, const fs::path& out_dir, GnmModel& model) {
  fs::copy(chain_dir, out_dir, fs::copy_options::recursive);
  MapStore store = MapStore::open(out_dir, MapStore::Access::kWrite);
  MapBuild b;
  const app::PruneOutcome pruned = app::pruneMap(store, model, {}, /*dry_run=*/false);
  b.nodes_before = pruned.nodes_before;
  b.nodes_after = pruned.nodes_after;
  app::LinkRequest request;
  request.all_embeddings = true;  // the navigator relocalises over every node
  const app::LinkOutcome linked = app::linkMap(store, model, request);
  b.links = linked.report.added.size();
  b.posed_links = linked.posed.posed;
  store.setModel(model.name());
  return b;
}

EpisodeTask repeatTask(const TeachRun& teach, const EpisodeLimits& limits) {
  EpisodeTask task;
  task.name = "g0";
  task.start = teach.start;
  task.goal = teach.goal;
  task.goal_image = teach.goal_image;
  task.goal_node = teach.last_node;
  task.start_node = teach.first_node;
  task.reference = teach.route;
  task.shortest = teach.length();
  task.time_limit = std::max(limits.min_time, limits.time_factor * teach.duration);
  task.describe = "the teach route's last frame, " + std::to_string(teach.length()) + " m";
  return task;
}

EpisodeResult runEpisode(const EpisodeSpec& spec, const EpisodeTask& task, GnmModel& model) {
  const bool authors = spec.method == Method::kAuthors;
  RobotConfig robot = spec.robot;
  NavigatorOptions nopt;
  if (authors) {
    nopt = NavigatorOptions::authors();
    robot.controller = ControllerConfig{};  // their conversion, waypoint 2
    robot.controller.type = "authors";
    robot.controller.waypoint_index = 2;
  } else if (spec.method == Method::kPolicy) {
    nopt.taught_path_weight = 0.0;  // the GNM's own waypoints
  }
  NavigatorSetup setup(spec.map_dir.string(), model, robot, nopt);
  GoalSpec goal;
  // The authors' navigate.py takes a node index: the route's last node where the task has one
  // (a repeat over their chain); otherwise the photo, matched to a node by the same model.
  const bool authors_node = authors && task.goal_node >= 0 && task.start_node >= 0;
  if (authors_node) {
    goal.kind = GoalSpec::Kind::kNode;
    goal.value = std::to_string(task.goal_node);
  } else {
    goal.kind = GoalSpec::Kind::kImage;
    goal.value = task.goal_image.string();
  }
  EpisodeResult res;
  std::optional<ResolvedGoal> rg;
  std::string refusal;
  try {
    rg = setup.setGoal(goal);
  } catch (const InputError& e) {
    // The navigator declined the goal before moving (it could not place the photo in the map).
    refusal = e.what();
  }
  if (rg && authors_node) setup.navigator().setStartNode(task.start_node);

  // The task's start, with Gaussian noise where it asks for it, redrawn while it overlaps
  // something.
  sim::Rng rng(spec.seed);
  sim::SimOptions so;
  so.world = spec.world;
  so.seed = spec.seed;
  so.degradations = spec.degradations;
  so.appearance_applied = spec.degradations.anyWorld();  // spec.world carries them
  const StartNoise noise = task.start_noise ? spec.start_noise : StartNoise{0.0, 0.0};
  std::unique_ptr<Robot> robot_ptr = sim::makeRobotNear(robot, so, task.start, noise, rng);
  Robot& r = *robot_ptr;
  const GroundTruth& gt = *groundTruthOf(r);
  const double start_clearance = gt.clearance();

  RunLogMeta meta = app::navigationLogMeta(robot, fs::absolute(spec.map_dir).string(), model.name(),
                                           goal, rg ? rg->node : -1);
  meta.world = spec.world_file;
  meta.sim_start = so.start;
  RunLog log(spec.run_dir, meta);

  Polyline trajectory{gt.truePose().translation()};
  double compute_ms = 0;
  NavigationResult nav;
  if (!rg) {
    nav.outcome = RunOutcome::kNoPath;
    nav.reason = "goal refused: " + refusal;
    log.finish("refused", nav.reason, 0);
  } else {
    NavigationRunOptions ro;
    ro.safety.time_limit = task.time_limit;
    ro.safety.lost_steps = spec.limits.lost_steps;
    ro.safety.stop_on_collision = true;
    ro.annotate = [&](RunLogStep& s) {
      s.true_pose = gt.truePose();
      trajectory.push_back(s.true_pose->translation());
      compute_ms += s.compute_ms;
    };
    ro.on_step = spec.on_step;
    ro.on_event = spec.on_event;
    r.start();
    nav = runNavigation(r, setup.navigator(), ro, &log);  // stops the robot, finishes the log
  }
  trajectory.push_back(gt.truePose().translation());

  res.outcome = rg ? toString(nav.outcome) : "refused";
  if (rg && goal.kind == GoalSpec::Kind::kImage) res.goal_match_distance = rg->image_distance;
  res.reason = nav.reason;
  res.reached = nav.reached();
  res.final_distance = (gt.truePose().translation() - task.goal.translation()).norm();
  res.driven = gt.distanceTravelled();
  RunFacts facts;
  facts.goal_in_map = task.goal_in_map;
  facts.goal_refused = !rg;
  facts.reached = res.reached;
  facts.outcome = res.outcome;
  facts.final_distance = res.final_distance;
  facts.driven = res.driven;
  const EpisodeVerdict verdict = judgeEpisode(facts, spec.success_radius);
  res.success = verdict.success;
  res.false_arrival = verdict.false_arrival;
  res.refused = verdict.refused;
  res.spl = successWeightedByPathLength(res.success && task.goal_in_map, task.shortest, res.driven);
  res.progress = !task.goal_in_map ? 0.0
                 : res.success     ? 1.0
                                   : routeProgress(task.reference, trajectory);
  res.collisions = gt.collisionCount();
  res.path_ratio = pathLengthRatio(task.reference, trajectory);
  res.time = nav.duration;
  res.steps = nav.steps;
  res.step_ms = nav.steps ? compute_ms / nav.steps : 0.0;
  res.start = *so.start;
  res.start_clearance = start_clearance;
  res.map_nodes = setup.map().nodeCount();
  return res;
}

}  // namespace gnm::eval
