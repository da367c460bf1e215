#include "mapping/pruner.h"

#include <gtest/gtest.h>

#include "tests/mapping/map_fixtures.h"

namespace gnm::test {
namespace {

TEST(Pruner, ThinsADenseChainToTheThreshold) {
  FakeMap f;
  const auto ids = f.addTraversal(eastward(0, 0, 13));  // one step apart
  FakeDistanceModel model;
  Pruner pruner(model, f.images, PrunerOptions{4.0});
  const PruneReport r = pruner.prune(f.map);
  // Kept: every fourth node (each gap exactly 4 steps), ends included.
  EXPECT_EQ(f.map.traversalNodes(0), (std::vector<NodeId>{0, 4, 8, 12}));
  EXPECT_EQ(r.removed.size(), 9u);
  EXPECT_EQ(f.map.edgeCount(), 3u);
  for (const auto& [key, e] : f.map.edges()) {
    EXPECT_EQ(e.kind, EdgeKind::kTemporal);
    EXPECT_DOUBLE_EQ(e.distance, 4.0);
    EXPECT_EQ(e.model, "fake");
  }
  EXPECT_EQ(f.map.components().size(), 1u);
  EXPECT_EQ(model.bad_contexts, 0u);
}

TEST(Pruner, NeverDropsNamedNodesOrEnds) {
  FakeMap f;
  const auto ids = f.addTraversal(eastward(0, 0, 7));
  f.map.setName(ids[1], "door");
  FakeDistanceModel model;
  const PruneReport r = Pruner(model, f.images, PrunerOptions{10.0}).prune(f.map);
  EXPECT_TRUE(f.map.hasNode(ids[0]));
  EXPECT_TRUE(f.map.hasNode(ids[1]));
  EXPECT_TRUE(f.map.hasNode(ids[6]));
  EXPECT_EQ(f.map.nodeCount(), 3u);
  EXPECT_EQ(r.kept_named, (std::vector<NodeId>{ids[1]}));
  EXPECT_TRUE(f.map.hasEdge(ids[1], ids[6]));
}

TEST(Pruner, KeepsNodesWhoseNeighboursAreFarApart) {
  FakeMap f;
  f.addTraversal(eastward(0, 0, 5, 3));  // three steps apart: any bypass is 6
  FakeDistanceModel model;
  const PruneReport r = Pruner(model, f.images, PrunerOptions{4.0}).prune(f.map);
  EXPECT_TRUE(r.removed.empty());
  EXPECT_EQ(f.map.nodeCount(), 5u);
}

TEST(Pruner, KeepsJunctionsReachableAndTheGraphConnected) {
  FakeMap f;
  const auto a = f.addTraversal(eastward(0, 0, 6));
  const auto b = f.addTraversal(eastward(0, 0, 6));  // the same corridor again
  // Cross links both ways between the traversals' middles.
  f.map.addEdge({a[2], b[3], 1.0, EdgeKind::kLinked, "fake"});
  f.map.addEdge({b[2], a[3], 1.0, EdgeKind::kLinked, "fake"});
  FakeDistanceModel model;
  const TopoMap before = f.map;
  Pruner(model, f.images, PrunerOptions{3.0}).prune(f.map);
  EXPECT_EQ(f.map.components().size(), 1u);
  EXPECT_LT(f.map.nodeCount(), before.nodeCount());
  // Every pair of surviving nodes reachable before is reachable after.
  auto reach = [](const TopoMap& m, NodeId s) {
    std::set<NodeId> seen{s};
    std::vector<NodeId> stack{s};
    while (!stack.empty()) {
      const NodeId u = stack.back();
      stack.pop_back();
      for (const MapEdge* e : m.outEdges(u))
        if (seen.insert(e->to).second) stack.push_back(e->to);
    }
    return seen;
  };
  for (const auto& [s, n] : f.map.nodes()) {
    const auto was = reach(before, s), is = reach(f.map, s);
    for (NodeId t : was)
      if (f.map.hasNode(t)) EXPECT_TRUE(is.count(t)) << s << " -> " << t;
  }
}

TEST(Pruner, KeepsJunctionsWithoutScoringThem) {
  FakeMap f;
  const auto hub = f.addTraversal(eastward(10, 0, 3));  // hub[1] is the junction
  for (int i = 0; i < 5; ++i) {
    const auto spoke = f.addTraversal(eastward(0, 2 + i, 2));
    f.map.addEdge({spoke[0], hub[1], 1.0, EdgeKind::kLinked, "fake"});
    f.map.addEdge({hub[1], spoke[1], 1.0, EdgeKind::kLinked, "fake"});
  }
  FakeDistanceModel model;
  PrunerOptions opt{100.0};
  opt.max_pairs = 16;  // hub[1] has 6 x 6 pairs
  const PruneReport r = Pruner(model, f.images, opt).prune(f.map);
  EXPECT_TRUE(f.map.hasNode(hub[1]));
  EXPECT_EQ(r.kept_junctions, 1u);
}

}  // namespace
}  // namespace gnm::test
