#include "mapping/topo_map.h"

#include <gtest/gtest.h>

#include "core/errors.h"
#include "tests/mapping/map_fixtures.h"

namespace gnm::test {
namespace {

TEST(TopoMap, AddsNodesAndDirectedEdges) {
  FakeMap f;
  const auto ids = f.addTraversal(eastward(0, 0, 4));
  EXPECT_EQ(f.map.nodeCount(), 4u);
  EXPECT_EQ(f.map.edgeCount(), 3u);
  EXPECT_TRUE(f.map.hasEdge(ids[0], ids[1]));
  EXPECT_FALSE(f.map.hasEdge(ids[1], ids[0]));                                // directed
  EXPECT_FALSE(f.map.addEdge({ids[0], ids[1], 5.0, EdgeKind::kManual, ""}));  // already there
  EXPECT_DOUBLE_EQ(f.map.edge(ids[0], ids[1]).distance, 1.0);
  f.map.setEdge({ids[0], ids[1], 5.0, EdgeKind::kManual, ""});
  EXPECT_DOUBLE_EQ(f.map.edge(ids[0], ids[1]).distance, 5.0);
  EXPECT_EQ(f.map.outEdges(ids[1]).size(), 1u);
  EXPECT_EQ(f.map.inEdges(ids[1]).size(), 1u);
  EXPECT_THROW(f.map.addEdge({ids[0], ids[0], 1.0, EdgeKind::kManual, ""}), InputError);
  EXPECT_THROW(f.map.addEdge({ids[0], 99, 1.0, EdgeKind::kManual, ""}), InputError);
  EXPECT_THROW(f.map.addEdge({ids[0], ids[2], -1.0, EdgeKind::kManual, ""}), InputError);
}

TEST(TopoMap, RemovingANodeRemovesItsEdges) {
  FakeMap f;
  const auto ids = f.addTraversal(eastward(0, 0, 3));
  f.map.addEdge({ids[2], ids[1], 3.0, EdgeKind::kManual, ""});
  f.map.removeNode(ids[1]);
  EXPECT_EQ(f.map.edgeCount(), 0u);
  EXPECT_TRUE(f.map.outEdges(ids[0]).empty());
  EXPECT_TRUE(f.map.inEdges(ids[2]).empty());
  EXPECT_TRUE(f.map.outEdges(ids[2]).empty());
  EXPECT_EQ(f.map.traversalNodes(0), (std::vector<NodeId>{ids[0], ids[2]}));
  EXPECT_THROW(f.map.node(ids[1]), InputError);
}

TEST(TopoMap, NamesAreUniqueWordsAndResolve) {
  FakeMap f;
  const auto ids = f.addTraversal(eastward(0, 0, 3));
  f.map.setName(ids[2], "kitchen");
  EXPECT_EQ(f.map.resolve("kitchen"), ids[2]);
  EXPECT_EQ(f.map.resolve("1"), ids[1]);
  EXPECT_THROW(f.map.setName(ids[0], "kitchen"), InputError);
  EXPECT_THROW(f.map.setName(ids[0], "12"), InputError);
  EXPECT_THROW(f.map.setName(ids[0], "two words"), InputError);
  EXPECT_THROW(f.map.resolve("garage"), InputError);
  EXPECT_THROW(f.map.resolve("77"), InputError);
  f.map.setName(ids[2], "");
  EXPECT_FALSE(f.map.findByName("kitchen"));
  try {
    f.map.resolve("77");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no node 77"), std::string::npos) << e.what();
  }
}

TEST(TopoMap, TagsAndTraversalOrder) {
  FakeMap f;
  const auto a = f.addTraversal(eastward(0, 0, 3));
  const auto b = f.addTraversal(northward(5, 0, 2));
  f.map.addTag(a[0], "door");
  f.map.addTag(a[0], "door");
  EXPECT_EQ(f.map.node(a[0]).tags.size(), 1u);
  EXPECT_THROW(f.map.removeTag(a[0], "window"), InputError);
  f.map.removeTag(a[0], "door");
  EXPECT_TRUE(f.map.node(a[0]).tags.empty());
  EXPECT_EQ(f.map.traversals(), (std::vector<int>{0, 1}));
  EXPECT_EQ(f.map.traversalNodes(1), b);
  EXPECT_EQ(f.map.previousInTraversal(a[2]), a[1]);
  EXPECT_FALSE(f.map.previousInTraversal(b[0]));
  EXPECT_EQ(f.map.nextTraversal(), 2);
}

TEST(TopoMap, ComponentsAreWeak) {
  FakeMap f;
  const auto a = f.addTraversal(eastward(0, 0, 3));
  const auto b = f.addTraversal(northward(5, 0, 2));
  EXPECT_EQ(f.map.components().size(), 2u);
  f.map.addEdge({b[1], a[0], 4.0, EdgeKind::kLinked, "fake"});
  EXPECT_EQ(f.map.components().size(), 1u);
}

TEST(TopoMap, CopiesAreIndependentSnapshots) {
  FakeMap f;
  const auto a = f.addTraversal(eastward(0, 0, 3));
  TopoMap copy = f.map;
  f.map.removeNode(a[1]);
  EXPECT_EQ(copy.nodeCount(), 3u);
  EXPECT_EQ(copy.edgeCount(), 2u);
  EXPECT_EQ(copy.outEdges(a[0]).size(), 1u);
}

}  // namespace
}  // namespace gnm::test
