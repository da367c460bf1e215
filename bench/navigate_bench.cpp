// One navigation step (localise over the window + act: the model's distances to the window's
// node images, waypoints toward the subgoal, the controller) with the shipped model, on a
// LoCoBot map of a held-out office, for this project's navigator (pruned + linked map) and the
// authors' recipe (chain map). Frames come from a second drive along the teach route, rendered
// before timing. Figures: docs/BENCHMARKS.md ("Navigation (closed loop)").
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>
#include <vector>

#include "eval/episode.h"
#include "policy/gnm_model.h"
#include "policy/navigator_setup.h"
#include "robots/robot_catalog.h"
#include "robots/robot_factory.h"
#include "robots/sim/ground_truth.h"
#include "robots/sim/sim_options.h"
#include "robots/sim/world_generator.h"
#include "robots/teleop/path_teleop.h"

namespace {
using namespace gnm;
namespace fs = std::filesystem;

struct Fixture {
  RobotConfig robot;
  std::unique_ptr<GnmModel> model;
  eval::TeachRun teach;
  fs::path gnm_map;
  std::vector<Frame> frames;
};

const Fixture& fixture() {
  static std::unique_ptr<Fixture> f;
  if (f) return *f;
  f = std::make_unique<Fixture>();
  f->robot = RobotCatalog().load("locobot");
  f->model = GnmModel::load(std::string(GNM_SOURCE_DIR) + "/examples/models/gnm_sim.yaml");
  sim::GeneratorOptions g;
  g.seed = 1001;
  g.width = 12;
  g.depth = 10;
  auto world = std::make_shared<const sim::World>(sim::generateWorld(g));
  const fs::path dir = fs::path(GNM_BENCH_TMP) / "navigate_bench";
  fs::remove_all(dir);
  fs::create_directories(dir);
  eval::RouteSpec rs;
  for (int k = 0; k < 10; ++k) {
    const auto path = eval::planTeachRoute(*world, f->robot, rs, 0, k, nullptr);
    if (!path) continue;
    f->teach = eval::recordTeach(world, f->robot, *path, dir / ("teach" + std::to_string(k)), 1);
    if (f->teach.completed) break;
  }
  f->gnm_map = dir / "map_gnm";
  eval::buildGnmMap(f->teach.map_dir, f->gnm_map, *f->model);
  // The frames of a second drive along the route (another odometry seed).
  sim::SimOptions so;
  so.world = world;
  so.seed = 2;
  so.start = f->teach.path.start;
  auto robot = makeRobot(f->robot, &so);
  const GroundTruth& gt = *groundTruthOf(*robot);
  PathTeleop teleop(f->teach.path, f->robot, [&gt] { return gt.truePose(); });
  robot->start();
  while (auto frame = robot->nextFrame(1.0)) {
    const auto cmd = teleop.next(*frame);
    if (!cmd) break;
    robot->command(*cmd);
    f->frames.push_back(*frame);
  }
  return *f;
}

void navigateSteps(benchmark::State& state, bool authors) {
  const Fixture& f = fixture();
  RobotConfig robot = f.robot;
  NavigatorOptions o = authors ? NavigatorOptions::authors() : NavigatorOptions{};
  NavigatorSetup setup((authors ? f.teach.map_dir : f.gnm_map).string(), *f.model, robot, o);
  GoalSpec goal;
  goal.kind = authors ? GoalSpec::Kind::kNode : GoalSpec::Kind::kImage;
  goal.value = authors ? std::to_string(f.teach.last_node) : f.teach.goal_image.string();
  setup.setGoal(goal);
  if (authors) setup.navigator().setStartNode(f.teach.first_node);
  std::size_t i = 0, window = 0, steps = 0;
  for (auto _ : state) {
    if (i == f.frames.size()) {
      state.PauseTiming();
      setup.setGoal(goal);
      if (authors) setup.navigator().setStartNode(f.teach.first_node);
      i = 0;
      state.ResumeTiming();
    }
    const NavigatorStep s = setup.navigator().step(f.frames[i++]);
    if (s.ready) {
      window += s.localization.scores.size();
      ++steps;
    }
    benchmark::DoNotOptimize(s.command);
  }
  state.counters["nodes_scored"] = steps ? double(window) / steps : 0.0;
  state.counters["map_nodes"] = static_cast<double>(setup.map().nodeCount());
}

void BM_NavigatorStepGnm(benchmark::State& state) { navigateSteps(state, false); }
void BM_NavigatorStepAuthors(benchmark::State& state) { navigateSteps(state, true); }
BENCHMARK(BM_NavigatorStepGnm)->Unit(benchmark::kMillisecond)->MinTime(5.0);
BENCHMARK(BM_NavigatorStepAuthors)->Unit(benchmark::kMillisecond)->MinTime(5.0);

}  // namespace

BENCHMARK_MAIN();
