#include "mapping/planner.h"

#include <gtest/gtest.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/spaces/SE2StateSpace.h>

#include "core/errors.h"
#include "tests/mapping/map_fixtures.h"

namespace gnm::test {
namespace {

TopoMap diamond() {
  // 0 -> 1 -> 3 costs 2 + 2; 0 -> 2 -> 3 costs 1 + 5; 3 -> 0 closes a loop backwards.
  TopoMap m;
  for (NodeId i = 0; i < 5; ++i) {
    MapNode n;
    n.id = i;
    n.image = "images/" + std::to_string(i) + ".png";
    n.odometry = Pose2(double(i), 2.0 * i, 0.1 * i);
    m.addNode(n);
  }
  m.addEdge({0, 1, 2.0, EdgeKind::kTemporal, ""});
  m.addEdge({1, 3, 2.0, EdgeKind::kLinked, "gnm"});
  m.addEdge({0, 2, 1.0, EdgeKind::kTemporal, ""});
  m.addEdge({2, 3, 5.0, EdgeKind::kTemporal, ""});
  m.addEdge({3, 0, 1.0, EdgeKind::kManual, ""});
  return m;  // node 4 is isolated
}

TEST(Planner, FindsTheCheapestDirectedRoute) {
  const TopoMap m = diamond();
  Planner p(m);
  const auto path = p.plan(0, 3);
  ASSERT_TRUE(path);
  EXPECT_EQ(path->nodes, (std::vector<NodeId>{0, 1, 3}));
  EXPECT_DOUBLE_EQ(path->cost, 4.0);
  ASSERT_EQ(path->edges.size(), 2u);
  EXPECT_EQ(path->edges[1].kind, EdgeKind::kLinked);
  EXPECT_EQ(path->edges[1].model, "gnm");
  // Backwards only through the manual edge 3 -> 0.
  const auto back = p.plan(3, 1);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->nodes, (std::vector<NodeId>{3, 0, 1}));
  EXPECT_FALSE(p.plan(1, 4));
  EXPECT_FALSE(p.plan(4, 0));
  EXPECT_EQ(p.plan(2, 2)->nodes, (std::vector<NodeId>{2}));
  EXPECT_THROW(p.plan(0, 9), InputError);
}

TEST(Planner, PlannerDataHoldsSe2StatesAndCostWeights) {
  const TopoMap m = diamond();
  Planner p(m);
  const auto& data = p.plannerData();
  EXPECT_EQ(data.numVertices(), 5u);
  EXPECT_EQ(data.numEdges(), 5u);
  const auto* s =
      data.getVertex(p.vertexIndex(3)).getState()->as<ompl::base::SE2StateSpace::StateType>();
  EXPECT_DOUBLE_EQ(s->getX(), 3.0);
  EXPECT_DOUBLE_EQ(s->getY(), 6.0);
  ompl::base::Cost w;
  ASSERT_TRUE(data.getEdgeWeight(p.vertexIndex(2), p.vertexIndex(3), &w));
  EXPECT_DOUBLE_EQ(w.value(), 5.0);
  EXPECT_FALSE(data.edgeExists(p.vertexIndex(3), p.vertexIndex(2)));  // directed
}

TEST(Planner, FollowsEditsAndKeepsIdsAcrossRenumbering) {
  TopoMap m = diamond();
  Planner p(m);
  p.setEdge({2, 3, 0.5, EdgeKind::kManual, ""});  // re-weight: now 0 -> 2 -> 3 wins
  EXPECT_EQ(p.plan(0, 3)->nodes, (std::vector<NodeId>{0, 2, 3}));
  EXPECT_EQ(p.plan(0, 3)->edges[1].kind, EdgeKind::kManual);
  p.removeNode(1);  // PlannerData renumbers 2, 3, 4 down by one
  EXPECT_EQ(p.vertexCount(), 4u);
  EXPECT_EQ(p.nodeAt(p.vertexIndex(3)), 3);
  EXPECT_EQ(p.plan(0, 3)->nodes, (std::vector<NodeId>{0, 2, 3}));
  EXPECT_THROW(p.plan(1, 3), InputError);
  p.removeEdge(2, 3);
  EXPECT_FALSE(p.plan(0, 3));
  MapNode extra;
  extra.id = 10;
  p.addNode(extra);
  p.setEdge({0, 10, 1.0, EdgeKind::kManual, ""});
  p.setEdge({10, 3, 1.0, EdgeKind::kManual, ""});
  EXPECT_EQ(p.plan(0, 3)->nodes, (std::vector<NodeId>{0, 10, 3}));
  const auto all = p.distancesFrom(0);
  EXPECT_EQ(all.size(), 4u);  // 0, 2, 10, 3 (4 is unreachable)
}

TEST(Planner, MatchesBruteForceOnARandomGraph) {
  TopoMap m;
  const int n = 60;
  for (NodeId i = 0; i < n; ++i) {
    MapNode node;
    node.id = i * 3;  // ids are not indices
    m.addNode(node);
  }
  unsigned seed = 7;
  auto rnd = [&] { return seed = seed * 1103515245u + 12345u, (seed >> 8) % 1000; };
  for (int k = 0; k < 300; ++k) {
    const NodeId a = (rnd() % n) * 3, b = (rnd() % n) * 3;
    if (a != b) m.addEdge({a, b, 0.1 + rnd() / 100.0, EdgeKind::kLinked, ""});
  }
  // Bellman-Ford reference.
  std::map<NodeId, double> ref;
  for (const auto& [id, node] : m.nodes()) ref[id] = 1e300;
  ref[0] = 0;
  for (int it = 0; it < n; ++it)
    for (const auto& [key, e] : m.edges())
      ref[e.to] = std::min(ref[e.to], ref[e.from] + e.distance);
  Planner p(m);
  for (const auto& [id, d] : ref) {
    const auto path = p.plan(0, id);
    if (d > 1e299) {
      EXPECT_FALSE(path) << id;
      continue;
    }
    ASSERT_TRUE(path) << id;
    EXPECT_NEAR(path->cost, d, 1e-9) << id;
    double sum = 0;
    for (const auto& e : path->edges) sum += m.edge(e.from, e.to).distance;
    EXPECT_NEAR(sum, d, 1e-9);
  }
}

}  // namespace
}  // namespace gnm::test
