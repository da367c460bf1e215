#include "eval/episode.h"

#include <cmath>
#include <numbers>
#include <opencv2/imgcodecs.hpp>

#include "core/errors.h"
#include "mapping/linker.h"
#include "mapping/map_store.h"
#include "mapping/node_embeddings.h"
#include "mapping/node_images.h"
#include "mapping/pruner.h"
#include "mapping/recorder.h"
#include "policy/navigator_run.h"
#include "policy/navigator_setup.h"
#include "policy/run_log.h"
#include "robots/robot_factory.h"
#include "robots/sim/ground_truth.h"
#include "robots/sim/rng.h"
#include "robots/sim/route_planner.h"
#include "robots/sim/sim_options.h"
#include "robots/teleop/path_teleop.h"

namespace gnm::eval {
namespace fs = std::filesystem;

namespace {
// The scripted operator looks this far ahead on the route: shorter than the path teleop's
// default so that the teach traversal keeps to the planned clearance through doors.
constexpr double kTeachLookahead = 0.4;
// Seconds of robot time without a camera frame before a teach traversal is abandoned.
constexpr double kNoFrameLimit = 5.0;
// Start poses drawn until one is free of obstacles.
constexpr int kStartDraws = 50;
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
                     const TeleopPath& path, const fs::path& map_dir, std::uint64_t seed) {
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
    MapStore store = MapStore::create(map_dir, robot.name);
    RecorderOptions ropt;
    ropt.dt = 1.0;
    Recorder recorder(store, robot.name, robot.frame_rate, ropt);
    PathTeleop teleop(path, robot, [&gt] { return gt.truePose(); });
    r.start();
    double last_frame = r.clock().now();
    std::optional<Frame> last;
    while (true) {
      const auto frame = r.nextFrame(1.0);
      if (!frame) {
        if (r.clock().now() - last_frame > kNoFrameLimit) break;
        continue;
      }
      last_frame = frame->stamp;
      r.pollEvents();
      const auto command = teleop.next(*frame);
      if (!command) break;
      r.command(*command);
      recorder.addFrame(*frame);
      if (t.route.empty()) t.start = gt.truePose();
      t.goal = gt.truePose();
      t.route.push_back(t.goal.translation());
      last = frame;
    }
    r.stop();
    recorder.finish();
    t.outcome = teleop.outcomeName();
    t.collisions = gt.collisionCount();
    t.completed = teleop.outcome() == PathTeleop::Outcome::kReached && t.collisions == 0;
    t.duration = recorder.status().elapsed;
    if (!last) throw std::runtime_error("teach traversal: the robot gave no camera frame");
    t.goal_image = map_dir / "goal.png";
    cv::imwrite(t.goal_image.string(), last->image);
  }
  const TopoMap map = MapStore::open(map_dir).load();
  const auto chain = map.traversalNodes(map.traversals().front());
  t.first_node = chain.front();
  t.last_node = chain.back();
  t.nodes = chain.size();
  return t;
}

MapBuild buildGnmMap(const fs::path& chain_dir, const fs::path& out_dir, GnmModel& model) {
  fs::copy(chain_dir, out_dir, fs::copy_options::recursive);
  MapStore store = MapStore::open(out_dir, MapStore::Access::kWrite);
  TopoMap map = store.load();
  MapBuild b;
  b.nodes_before = map.nodeCount();
  NodeImages images(store.dir());
  Pruner(model, images).prune(map);
  store.save(map);
  map = store.load();
  NodeEmbeddings embeddings(model, map, images);
  b.links = Linker(model, images).link(map, embeddings).added.size();
  store.save(map);
  embeddings.computeAll();
  store.saveEmbeddings(model.name(), embeddings.all());
  store.setModel(model.name());
  b.nodes_after = map.nodeCount();
  return b;
}

EpisodeResult runEpisode(const EpisodeSpec& spec, const TeachRun& teach, GnmModel& model) {
  const bool authors = spec.method == Method::kAuthors;
  RobotConfig robot = spec.robot;
  NavigatorOptions nopt;
  if (authors) {
    nopt = NavigatorOptions::authors();
    robot.controller = ControllerConfig{};  // their conversion, waypoint 2
    robot.controller.type = "authors";
    robot.controller.waypoint_index = 2;
  }
  NavigatorSetup setup(spec.map_dir.string(), model, robot, nopt);
  GoalSpec goal;
  if (authors) {
    goal.kind = GoalSpec::Kind::kNode;
    goal.value = std::to_string(teach.last_node);
  } else {
    goal.kind = GoalSpec::Kind::kImage;
    goal.value = teach.goal_image.string();
  }
  const ResolvedGoal rg = setup.setGoal(goal);
  if (authors) setup.navigator().setStartNode(teach.first_node);

  // Near the teach start: Gaussian noise on the true pose, redrawn while it overlaps something.
  sim::Rng rng(spec.seed);
  std::unique_ptr<Robot> robot_ptr;
  sim::SimOptions so;
  so.world = spec.world;
  so.seed = spec.seed;
  so.degradations = spec.degradations;
  for (int k = 0; !robot_ptr; ++k) {
    const double yaw_sd = spec.start_noise.yaw_deg * std::numbers::pi / 180.0;
    so.start = k + 1 < kStartDraws
                   ? Pose2(teach.start.x() + spec.start_noise.position * rng.normal(),
                           teach.start.y() + spec.start_noise.position * rng.normal(),
                           teach.start.yaw() + yaw_sd * rng.normal())
                   : teach.start;
    try {
      robot_ptr = makeRobot(robot, &so);
    } catch (const InputError&) {
      if (k + 1 >= kStartDraws) throw;
    }
  }
  Robot& r = *robot_ptr;
  const GroundTruth& gt = *groundTruthOf(r);
  const double start_clearance = gt.clearance();

  RunLogMeta meta;
  meta.robot = robot.name;
  meta.robot_file = robot.file;
  meta.map = fs::absolute(spec.map_dir).string();
  meta.model = model.name();
  meta.goal_kind = GoalSpec::kindName(goal.kind);
  meta.goal_value = goal.value;
  meta.goal_node = rg.node;
  meta.frame_rate = robot.frame_rate;
  meta.world = spec.world_file;
  meta.sim_start = so.start;
  RunLog log(spec.run_dir, meta);

  Polyline trajectory{gt.truePose().translation()};
  double compute_ms = 0;
  NavigationRunOptions ro;
  ro.safety.time_limit = std::max(spec.limits.min_time, spec.limits.time_factor * teach.duration);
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
  NavigationResult nav;
  try {
    nav = runNavigation(r, setup.navigator(), ro, &log);
  } catch (const std::exception& e) {
    r.stop();
    log.finish("failed", e.what(), 0);
    throw;
  }
  log.finish(toString(nav.outcome), nav.reason, nav.duration);
  trajectory.push_back(gt.truePose().translation());

  EpisodeResult res;
  res.outcome = toString(nav.outcome);
  res.reason = nav.reason;
  res.reached = nav.reached();
  res.final_distance = (gt.truePose().translation() - teach.goal.translation()).norm();
  res.success = res.reached && res.final_distance <= spec.success_radius;
  res.progress = res.success ? 1.0 : routeProgress(teach.route, trajectory);
  res.collisions = gt.collisionCount();
  res.path_ratio = pathLengthRatio(teach.route, trajectory);
  res.time = nav.duration;
  res.steps = nav.steps;
  res.step_ms = nav.steps ? compute_ms / nav.steps : 0.0;
  res.start = *so.start;
  res.start_clearance = start_clearance;
  res.map_nodes = setup.map().nodeCount();
  return res;
}

}  // namespace gnm::eval
