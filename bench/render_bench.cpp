// Simulator speed: camera rendering (two-level DDA through the brick grid) next to OctoMap's
// castRay per pixel on the same world, and simulated seconds per wall second for a LoCoBot
// driving a route at 4 Hz with rendering. Figures: docs/BENCHMARKS.md ("Simulator").
#include <benchmark/benchmark.h>
#include <octomap/ColorOcTree.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <vector>

#include "robots/robot_catalog.h"
#include "robots/sim/occupancy_map.h"
#include "robots/sim/renderer.h"
#include "robots/sim/route_planner.h"
#include "robots/sim/sim_robot.h"
#include "robots/sim/world_generator.h"
#include "robots/teleop/path_teleop.h"

namespace {

using namespace gnm;
using namespace gnm::sim;

constexpr int kPoses = 16;

struct Scene {
  std::shared_ptr<const World> world;
  std::vector<Pose2> poses;  // free poses spread over the world
  std::unique_ptr<octomap::ColorOcTree> tree;
};

// Worlds are generated once per process: office (indoor, short rays) and campus (open, long).
const Scene& scene(const std::string& style) {
  static std::map<std::string, std::unique_ptr<Scene>> scenes;
  auto& s = scenes[style];
  if (s) return *s;
  s = std::make_unique<Scene>();
  GeneratorOptions g;
  g.style = style;
  g.seed = 1;
  s->world = std::make_shared<const World>(generateWorld(g));
  const OccupancyMap map(*s->world, BodyBand{});
  Rng rng(7);
  while (static_cast<int>(s->poses.size()) < kPoses) {
    const WorldBounds b = s->world->bounds();
    const double x = rng.uniform(b.min_x, b.max_x), y = rng.uniform(b.min_y, b.max_y);
    if (map.clearance(x, y) >= 0.4) s->poses.emplace_back(x, y, rng.uniform(-3.14, 3.14));
  }
  s->tree = s->world->toOcTree();
  return *s;
}

CameraConfig camera(bool fisheye, int w, int h) {
  CameraConfig c;
  c.width = w;
  c.height = h;
  c.model = fisheye ? CameraModel::kFisheye : CameraModel::kPinhole;
  c.fov_deg = fisheye ? 120 : 90;
  c.mount_height = 0.45;
  return c;
}

// Args: style, fisheye, width, height, threads.
void BM_Render(benchmark::State& state) {
  const Scene& s = scene(worldStyleNames().at(state.range(0)));
  RenderOptions o;
  o.threads = static_cast<int>(state.range(4));
  const Renderer r(*s.world, camera(state.range(1), state.range(2), state.range(3)), o);
  cv::Mat img;
  int n = 0;
  for (auto _ : state) {
    r.render(s.poses[n++ % kPoses], img);
    benchmark::DoNotOptimize(img.data);
  }
  state.SetLabel(worldStyleNames().at(state.range(0)) + (state.range(1) ? " fisheye" : " pinhole"));
}

// The baseline: OctoMap castRay for every pixel (ignoring unknown cells, same max range), then
// a lookup of the hit voxel's colour. Args as BM_Render (one thread).
void BM_CastRay(benchmark::State& state) {
  const Scene& s = scene(worldStyleNames().at(state.range(0)));
  const Renderer r(*s.world, camera(state.range(1), state.range(2), state.range(3)), {});
  const int w = static_cast<int>(state.range(2)), h = static_cast<int>(state.range(3));
  std::vector<Eigen::Vector3d> rays;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) rays.push_back(r.pixelRay(u, v));
  cv::Mat img(h, w, CV_8UC3);
  int n = 0;
  for (auto _ : state) {
    const Eigen::Isometry3d cam = r.cameraPose(s.poses[n++ % kPoses]);
    const Eigen::Vector3d o = cam.translation();
    const octomap::point3d origin(o.x(), o.y(), o.z());
    for (int p = 0; p < w * h; ++p) {
      const Eigen::Vector3d d = cam.linear() * rays[p];
      octomap::point3d end;
      cv::Vec3b c(200, 180, 150);  // sky
      if (s.tree->castRay(origin, octomap::point3d(d.x(), d.y(), d.z()), end, true,
                          r.options().max_range)) {
        const octomap::ColorOcTreeNode* node = s.tree->search(end);
        if (node) c = cv::Vec3b(node->getColor().b, node->getColor().g, node->getColor().r);
      }
      img.at<cv::Vec3b>(p / w, p % w) = c;
    }
    benchmark::DoNotOptimize(img.data);
  }
  state.SetLabel(worldStyleNames().at(state.range(0)) + (state.range(1) ? " fisheye" : " pinhole"));
}

// A LoCoBot (160x120 fisheye, 4 Hz) following planned routes by pure pursuit in the office,
// rendering every frame. One iteration is one frame; the rate counter is simulated seconds per
// wall second. Arg: render threads.
void BM_SimDriveLoCoBot(benchmark::State& state) {
  const Scene& s = scene("office");
  const RobotConfig robot =
      RobotCatalog({std::string(GNM_SOURCE_DIR) + "/examples/robots"}).load("locobot");
  const RoutePlanner planner(*s.world, robot);
  RouteRequest req;
  req.length = 12;
  const Route route = planner.plan(req);
  TeleopPath path;
  path.waypoints = route.waypoints;
  std::unique_ptr<SimRobot> sim;
  std::unique_ptr<PathTeleop> teleop;
  auto restart = [&] {
    SimOptions o;
    o.world = s.world;
    o.start = route.start;
    o.render.threads = static_cast<int>(state.range(0));
    sim = std::make_unique<SimRobot>(robot, o);
    sim->start();
    teleop = std::make_unique<PathTeleop>(path, robot, [r = sim.get()] { return r->truePose(); });
  };
  restart();
  double simulated = 0;
  for (auto _ : state) {
    const auto frame = sim->nextFrame(1.0);
    simulated += 1.0 / robot.frame_rate;
    const auto cmd = teleop->next(*frame);
    if (!cmd) {
      state.PauseTiming();
      restart();
      state.ResumeTiming();
      continue;
    }
    sim->command(*cmd);
  }
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}

// A style as a benchmark argument: its place in worldStyleNames().
int styleArg(const std::string& name) {
  const auto& names = worldStyleNames();
  return static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
}

void renderArgs(benchmark::internal::Benchmark* b) {
  for (int style : {styleArg("office"), styleArg("campus")})
    for (int fisheye : {0, 1})
      for (auto [w, h] : {std::pair{85, 64}, std::pair{160, 120}})
        for (int threads : {1, 2}) b->Args({style, fisheye, w, h, threads});
  b->ArgNames({"world", "fisheye", "w", "h", "threads"});
}
void castRayArgs(benchmark::internal::Benchmark* b) {
  for (int style : {styleArg("office"), styleArg("campus")})
    for (int fisheye : {0, 1})
      for (auto [w, h] : {std::pair{85, 64}, std::pair{160, 120}}) b->Args({style, fisheye, w, h});
  b->ArgNames({"world", "fisheye", "w", "h"});
}

BENCHMARK(BM_Render)->Apply(renderArgs)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CastRay)->Apply(castRayArgs)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SimDriveLoCoBot)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
