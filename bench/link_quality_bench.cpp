// How many of the true links `map link` finds, and how many of its links are true, on maps
// recorded in the simulator: a teach traversal, a second traversal of the same route (another
// start offset, speed and odometry seed) and a third along another route. The ground truth is
// the simulator's true pose of every node, kept here beside the map (maps store odometry only).
//
//   build/bench/link_quality_bench [--benchmark_filter=office]
//   GNM_BENCH_MODEL=NAME.yaml selects the model (default: the shipped examples/models/gnm_sim);
//   GNM_BENCH_LINK_THRESHOLD=D the linker's threshold (default LinkerOptions::kDefaultThreshold).
//
// Counters (per world): precision = linked edges a -> b whose true poses are within 1 m and
// 45 deg of each other; recall = cross-traversal node pairs within 0.5 m and 20 deg that got an
// edge in at least one direction; node_recall = nodes of traversals 1 and 2 that have a true
// neighbour in another traversal and got at least one link to or from one.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "mapping/linker.h"
#include "mapping/map_store.h"
#include "mapping/node_embeddings.h"
#include "mapping/node_images.h"
#include "mapping/recorder.h"
#include "policy/gnm_model.h"
#include "robots/robot_catalog.h"
#include "robots/sim/route_planner.h"
#include "robots/sim/sim_robot.h"
#include "robots/sim/world_generator.h"
#include "robots/teleop/path_teleop.h"
#include "robots/teleop/teleop_path.h"

namespace {

namespace fs = std::filesystem;
using gnm::NodeId;
using gnm::Pose2;

constexpr double kTrueLinkDistance = 0.5;   // m: a pair the linker should join
constexpr double kTrueLinkHeading = 20.0;   // deg
constexpr double kPlausibleDistance = 1.0;  // m: a link that is not wrong
constexpr double kPlausibleHeading = 45.0;  // deg

double headingDiffDeg(const Pose2& a, const Pose2& b) {
  return std::abs(std::remainder(a.yaw() - b.yaw(), 2 * std::numbers::pi)) * 180.0 /
         std::numbers::pi;
}

bool within(const Pose2& a, const Pose2& b, double metres, double degrees) {
  return a.distanceTo(b) <= metres && headingDiffDeg(a, b) <= degrees;
}

std::string modelPath() {
  if (const char* m = std::getenv("GNM_BENCH_MODEL")) return m;
  return std::string(GNM_SOURCE_DIR) + "/examples/models/gnm_sim.yaml";
}

// Drives `path` from `start` and records it as one traversal; returns the true pose of every
// node it wrote, by id.
void recordTraversal(const gnm::RobotConfig& robot, std::shared_ptr<const gnm::sim::World> world,
                     gnm::TeleopPath path, const Pose2& start, std::uint64_t seed,
                     gnm::MapStore& store, gnm::DistanceModel& model,
                     std::map<NodeId, Pose2>& truth) {
  gnm::sim::SimOptions so;
  so.world = std::move(world);
  so.start = start;
  so.seed = seed;
  so.realtime = false;
  gnm::sim::SimRobot sim(robot, so);
  sim.start();
  gnm::PathTeleop teleop(path, robot, [&sim] { return sim.truePose(); });
  gnm::RecorderOptions ro;
  ro.dt = 1.0;
  gnm::Recorder recorder(store, robot.name, robot.frame_rate, ro, &model);
  Pose2 last_pose = sim.truePose();
  while (sim.trueTime() < 300.0) {
    const auto frame = sim.nextFrame(1.0);
    if (!frame) break;
    const auto cmd = teleop.next(*frame);
    if (!cmd) break;
    sim.command(*cmd);
    last_pose = sim.truePose();
    if (recorder.addFrame(*frame)) truth[*recorder.status().last_node] = last_pose;
  }
  sim.stop();
  const std::size_t before = recorder.status().nodes;
  recorder.finish();
  if (recorder.status().nodes > before) truth[*recorder.status().last_node] = last_pose;
}

void BM_LinkQuality(benchmark::State& state, const char* style, std::uint64_t seed) {
  const gnm::RobotConfig robot = gnm::RobotCatalog().load("locobot");
  gnm::sim::GeneratorOptions g;
  g.style = style;
  g.seed = seed;
  auto world = std::make_shared<const gnm::sim::World>(gnm::sim::generateWorld(g));
  gnm::sim::RoutePlanner planner(*world, robot);
  auto model = gnm::GnmModel::load(modelPath());

  gnm::sim::RouteRequest teach_req;
  teach_req.length = 12.0;
  teach_req.seed = seed;
  teach_req.margin = 0.15;
  auto planSome = [&planner](gnm::sim::RouteRequest req) {
    for (int attempt = 0;; ++attempt, ++req.seed) {  // a seed's endpoints may not connect
      try {
        return planner.plan(req);
      } catch (const std::exception&) {
        if (attempt == 20) throw;
      }
    }
  };
  gnm::sim::RouteRequest other_req = teach_req;
  other_req.seed = seed + 1000;
  const gnm::sim::Route teach = planSome(teach_req);
  const gnm::sim::Route other = planSome(other_req);
  auto pathOf = [&](const gnm::sim::Route& r, double speed) {
    gnm::TeleopPath p;
    p.robot = robot.name;
    p.waypoints = r.waypoints;
    p.speed = speed * robot.max_v;
    p.lookahead = 0.6;
    return p;
  };
  auto startOf = [](const gnm::sim::Route& r, double lateral) {
    const Eigen::Vector2d d = (r.waypoints[1] - r.waypoints[0]).normalized();
    const Eigen::Vector2d p = r.waypoints[0] + lateral * Eigen::Vector2d(-d.y(), d.x());
    return Pose2(p.x(), p.y(), std::atan2(d.y(), d.x()));
  };

  for (auto _ : state) {
    const fs::path dir = fs::path(GNM_BENCH_TMP) / ("link_quality_" + std::to_string(seed));
    fs::remove_all(dir);
    std::map<NodeId, Pose2> truth;
    {
      gnm::MapStore store = gnm::MapStore::create(dir, robot.name, model->name());
      recordTraversal(robot, world, pathOf(teach, 1.0), startOf(teach, 0.0), 1, store, *model,
                      truth);
    }
    for (int t = 1; t <= 2; ++t) {
      gnm::MapStore store = gnm::MapStore::open(dir, gnm::MapStore::Access::kWrite);
      if (t == 1)
        recordTraversal(robot, world, pathOf(teach, 0.7), startOf(teach, 0.15), 2, store, *model,
                        truth);
      else
        recordTraversal(robot, world, pathOf(other, 0.85), startOf(other, 0.0), 3, store, *model,
                        truth);
    }
    gnm::MapStore store = gnm::MapStore::open(dir);
    gnm::TopoMap map = store.load();
    gnm::NodeImages images(store.dir());
    gnm::NodeEmbeddings embeddings(*model, map, images);
    gnm::LinkerOptions link_options;
    if (const char* t = std::getenv("GNM_BENCH_LINK_THRESHOLD"))
      link_options.threshold = std::stod(t);
    const gnm::LinkReport report = gnm::Linker(*model, images, link_options).link(map, embeddings);
    state.counters["threshold"] = link_options.threshold;

    std::size_t plausible = 0;
    for (const auto& e : report.added)
      plausible += within(truth.at(e.from), truth.at(e.to), kPlausibleDistance, kPlausibleHeading);
    std::size_t true_pairs = 0, found_pairs = 0;
    std::map<NodeId, bool> node_has_true, node_linked;
    for (const auto& [a, node_a] : map.nodes())
      for (const auto& [b, node_b] : map.nodes()) {
        if (b <= a || node_a.traversal == node_b.traversal) continue;
        if (!within(truth.at(a), truth.at(b), kTrueLinkDistance, kTrueLinkHeading)) continue;
        ++true_pairs;
        node_has_true[a] = node_has_true[b] = true;
        const bool found = map.hasEdge(a, b) || map.hasEdge(b, a);
        found_pairs += found;
        if (found) node_linked[a] = node_linked[b] = true;
      }
    std::size_t nodes_with_true = 0, nodes_linked = 0;
    for (const auto& [id, has] : node_has_true) {
      if (map.node(id).traversal == 0) continue;
      ++nodes_with_true;
      nodes_linked += node_linked.count(id) > 0;
    }
    state.counters["nodes"] = static_cast<double>(map.nodes().size());
    state.counters["links"] = static_cast<double>(report.added.size());
    state.counters["precision"] =
        report.added.empty() ? 0.0 : double(plausible) / double(report.added.size());
    state.counters["true_pairs"] = static_cast<double>(true_pairs);
    state.counters["recall"] = true_pairs ? double(found_pairs) / double(true_pairs) : 0.0;
    state.counters["node_recall"] =
        nodes_with_true ? double(nodes_linked) / double(nodes_with_true) : 0.0;
    fs::remove_all(dir);
  }
}

BENCHMARK_CAPTURE(BM_LinkQuality, office, "office", 3001)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_LinkQuality, corridors, "corridors", 3002)
    ->Iterations(1)
    ->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_LinkQuality, warehouse, "warehouse", 3003)
    ->Iterations(1)
    ->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_LinkQuality, campus, "campus", 3004)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_LinkQuality, trail, "trail", 3005)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
