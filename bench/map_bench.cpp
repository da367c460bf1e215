// Topological map benchmarks: Dijkstra on synthetic graphs (PlannerData built once, then
// planned on), the cost of building the planning graph, and opening + planning on a 10k-node
// map on disk. Run: build/bench/map_bench (see docs/BENCHMARKS.md).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <random>
#include <unordered_map>

#include "mapping/linker.h"
#include "mapping/map_store.h"
#include "mapping/node_embeddings.h"
#include "mapping/node_images.h"
#include "mapping/planner.h"
#include "mapping/topo_map.h"
#include "policy/gnm_model.h"

namespace {
namespace fs = std::filesystem;
using gnm::EdgeKind;
using gnm::MapEdge;
using gnm::MapNode;
using gnm::NodeId;
using gnm::TopoMap;

// A random geometric graph like a large linked map: nodes scattered over a square at about one
// node per square metre (odometry poses), each with `degree` directed edges to its nearest
// neighbours weighted by distance (predicted steps ~ metres / 0.25).
TopoMap syntheticMap(int nodes, int degree, unsigned seed = 1) {
  std::mt19937 rng(seed);
  const double side = std::sqrt(static_cast<double>(nodes));
  std::uniform_real_distribution<double> u(0.0, side);
  TopoMap map;
  std::vector<std::pair<double, double>> xy(nodes);
  std::unordered_map<long long, std::vector<int>> grid;
  auto cell = [](double x, double y) {
    return (static_cast<long long>(std::floor(x)) << 32) ^ static_cast<long long>(std::floor(y));
  };
  for (int i = 0; i < nodes; ++i) {
    xy[i] = {u(rng), u(rng)};
    MapNode n;
    n.id = i;
    n.image = "images/" + std::to_string(i) + ".png";
    n.odometry = gnm::Pose2(xy[i].first, xy[i].second, 0.0);
    n.time = i;
    n.traversal = i / 1000;
    map.addNode(n);
    grid[cell(xy[i].first, xy[i].second)].push_back(i);
  }
  std::vector<std::pair<double, int>> near;
  for (int i = 0; i < nodes; ++i) {
    near.clear();
    for (int r = 1; static_cast<int>(near.size()) <= degree && r < side; ++r) {
      near.clear();
      for (int dx = -r; dx <= r; ++dx)
        for (int dy = -r; dy <= r; ++dy) {
          const auto it = grid.find(cell(xy[i].first + dx, xy[i].second + dy));
          if (it == grid.end()) continue;
          for (int j : it->second)
            if (j != i)
              near.emplace_back(std::hypot(xy[j].first - xy[i].first, xy[j].second - xy[i].second),
                                j);
        }
    }
    const int keep = std::min<int>(degree, static_cast<int>(near.size()));
    std::partial_sort(near.begin(), near.begin() + keep, near.end());
    for (int k = 0; k < keep; ++k)
      map.addEdge({i, near[k].second, near[k].first / 0.25, EdgeKind::kLinked, "synthetic"});
  }
  return map;
}

// The node farthest (by Euclidean distance) from node 0: Dijkstra settles nearly the whole graph.
NodeId farthestFrom0(const TopoMap& map) {
  NodeId best = 0;
  double d = -1;
  const auto& o = *map.node(0).odometry;
  for (const auto& [id, n] : map.nodes())
    if (n.odometry->distanceTo(o) > d) d = n.odometry->distanceTo(o), best = id;
  return best;
}

struct Prebuilt {
  TopoMap map;
  std::unique_ptr<gnm::Planner> planner;
  NodeId goal = 0;
};

Prebuilt& prebuilt(int nodes, int degree) {
  static std::map<std::pair<int, int>, std::unique_ptr<Prebuilt>> cache;
  auto& slot = cache[{nodes, degree}];
  if (!slot) {
    slot = std::make_unique<Prebuilt>();
    slot->map = syntheticMap(nodes, degree);
    slot->planner = std::make_unique<gnm::Planner>(slot->map);
    slot->goal = farthestFrom0(slot->map);
  }
  return *slot;
}

// Dijkstra across the whole graph (corner to far corner) on a prebuilt PlannerData.
void BM_Dijkstra(benchmark::State& state) {
  Prebuilt& p = prebuilt(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  std::size_t hops = 0;
  for (auto _ : state) {
    const auto path = p.planner->plan(0, p.goal);
    if (!path) state.SkipWithError("no path");
    hops = path ? path->nodes.size() : 0;
    benchmark::DoNotOptimize(path);
  }
  state.counters["nodes"] = static_cast<double>(p.map.nodeCount());
  state.counters["edges"] = static_cast<double>(p.map.edgeCount());
  state.counters["path_nodes"] = static_cast<double>(hops);
}
BENCHMARK(BM_Dijkstra)->Args({10000, 10})->Args({100000, 10})->Unit(benchmark::kMillisecond);

// Building the PlannerData (states, vertices, Cost-weighted edges) from a TopoMap in memory.
void BM_PlannerBuild(benchmark::State& state) {
  const TopoMap& map =
      prebuilt(static_cast<int>(state.range(0)), static_cast<int>(state.range(1))).map;
  for (auto _ : state) {
    gnm::Planner planner(map);
    benchmark::DoNotOptimize(planner.edgeCount());
  }
}
BENCHMARK(BM_PlannerBuild)
    ->Args({10000, 10})
    ->Args({100000, 10})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

// What `gnm plan` does on a 10k-node map on disk: open (metadata, image check), load every
// node and edge, build the planning graph, run Dijkstra.
void BM_OpenAndPlan10k(benchmark::State& state) {
  const fs::path dir = fs::path(GNM_BENCH_TMP) / "map_10k";
  const int nodes = 10000;
  if (!gnm::MapStore::exists(dir)) {
    fs::remove_all(dir);
    const TopoMap synthetic = syntheticMap(nodes, 10);
    gnm::MapStore store = gnm::MapStore::create(dir, "synthetic");
    const cv::Mat frame(64, 85, CV_8UC3, cv::Scalar(90, 120, 150));
    TopoMap map;
    for (const auto& [id, n] : synthetic.nodes()) {
      MapNode copy = n;
      copy.image = store.writeImage(id, frame);
      map.addNode(copy);
    }
    for (const auto& [key, e] : synthetic.edges()) map.addEdge(e);
    store.save(map);
  }
  NodeId goal = 0;
  {
    gnm::MapStore store = gnm::MapStore::open(dir);
    goal = farthestFrom0(store.load());
  }
  for (auto _ : state) {
    gnm::MapStore store = gnm::MapStore::open(dir);
    const TopoMap map = store.load();
    const auto path = gnm::Planner(map).plan(0, goal);
    if (!path) state.SkipWithError("no path");
    benchmark::DoNotOptimize(path);
  }
  state.counters["nodes"] = nodes;
}
BENCHMARK(BM_OpenAndPlan10k)->Unit(benchmark::kMillisecond);

// `map link` on a 1,000-node two-traversal map with a full-size GNM (GNM_BENCH_MODEL names its
// bundle, e.g. one exported by scripts/export_gnm.py from make_authors_checkpoint.py --width 1).
// Two 500-node traversals 0.25 m apart per node cross each other; images are textured noise at
// the LoCoBot's 160x120: the cost of linking depends on how many candidates are scored, not on
// what the images show. (What fraction of true links it finds needs a trained model and the
// simulator's ground truth; see docs/BENCHMARKS.md.)
void BM_Link1000(benchmark::State& state) {
  const char* bundle = std::getenv("GNM_BENCH_MODEL");
  if (!bundle) {
    state.SkipWithError("set GNM_BENCH_MODEL to a full-size GNM bundle (NAME.yaml)");
    return;
  }
  auto model = gnm::GnmModel::load(bundle);
  constexpr int kPerTraversal = 500;
  constexpr double kSpacing = 0.25;  // metres between nodes
  std::mt19937 rng(3);
  for (auto _ : state) {
    state.PauseTiming();
    TopoMap map;
    gnm::NodeImages images;
    for (int t = 0; t < 2; ++t) {
      for (int i = 0; i < kPerTraversal; ++i) {
        MapNode n;
        n.id = map.nextNodeId();
        n.image = "images/" + std::to_string(n.id) + ".png";
        const double s = (i - kPerTraversal / 2) * kSpacing;
        // Traversal 0 runs east, traversal 1 north; they cross at the middle (each in its own
        // odometry frame, as recorded).
        n.odometry = t == 0 ? gnm::Pose2(s, 0, 0) : gnm::Pose2(0, s, 1.5707963);
        n.time = i * 1.0;
        n.traversal = t;
        map.addNode(n);
        cv::Mat img(120, 160, CV_8UC3);
        cv::randu(img, cv::Scalar::all(0), cv::Scalar::all(255));
        images.put(map.node(n.id), img);
        if (i > 0) map.addEdge({n.id - 1, n.id, 4.0, EdgeKind::kTemporal, ""});
      }
    }
    gnm::NodeEmbeddings embeddings(*model, map, images);
    state.ResumeTiming();
    const gnm::LinkReport r =
        gnm::Linker(*model, images, gnm::LinkerOptions{}).link(map, embeddings);
    state.counters["candidate_pairs"] = static_cast<double>(r.candidate_pairs);
    state.counters["scored"] = static_cast<double>(r.scored);
    state.counters["model_calls"] = static_cast<double>(r.model_calls);
    state.counters["embeddings"] = static_cast<double>(r.embeddings_computed);
  }
}
BENCHMARK(BM_Link1000)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
