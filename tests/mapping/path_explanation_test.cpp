#include "mapping/path_explanation.h"

#include <gtest/gtest.h>

#include "core/errors.h"
#include "mapping/map_store.h"
#include "mapping/planner.h"
#include "mapping/recorder.h"
#include "mapping/world_start.h"
#include "tests/mapping/map_fixtures.h"
#include "tests/support/run_gnm.h"

namespace gnm::test {
namespace {

// `count` nodes of traversal `t` from id `first`, one a second, chained by temporal edges.
void chain(TopoMap& m, int t, NodeId first, int count) {
  for (int i = 0; i < count; ++i) {
    MapNode n;
    n.id = first + i;
    n.image = "images/" + std::to_string(n.id) + ".png";
    n.odometry = Pose2(0.5 * i, 0.0, 0.0);
    n.time = i;
    n.traversal = t;
    m.addNode(n);
    if (i > 0) m.addEdge({n.id - 1, n.id, 1.0, EdgeKind::kTemporal, ""});
  }
}

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(ExplainNoPath, OneTraversalHasNoWayBackAndSaysHowToRecordIt) {
  TopoMap m;
  chain(m, 0, 0, 39);
  ASSERT_FALSE(Planner(m).plan(38, 0));
  const std::string s = explainNoPath(m, 38, 0);
  EXPECT_TRUE(has(s,
                  "no path from node 38 back to node 0: the map has only traversal 0 "
                  "(outbound, node 0 to node 38)"))
      << s;
  EXPECT_TRUE(has(s, "record the return with `gnm map record --append`")) << s;
}

TEST(ExplainNoPath, TraversalsThatNoEdgeJoinsAreToldToLink) {
  TopoMap m;
  chain(m, 0, 0, 5);
  chain(m, 1, 5, 5);
  const std::string s = explainNoPath(m, 2, 7);
  EXPECT_TRUE(has(s, "no path from node 2 to node 7: no edge joins them")) << s;
  EXPECT_TRUE(has(s, "traversal 1 (node 5 to node 9)")) << s;
  EXPECT_TRUE(has(s, "`gnm map link")) << s;
}

TEST(ExplainNoPath, AReturnThatIsNotLinkedIsToldToLink) {
  TopoMap m;
  chain(m, 0, 0, 5);
  chain(m, 1, 5, 5);  // the return, recorded but joined to nothing
  const std::string s = explainNoPath(m, 4, 0);
  EXPECT_TRUE(has(s,
                  "no path from node 4 back to node 0: edges point the way each traversal was "
                  "driven, and traversal 1 (node 5 to node 9) is not joined"))
      << s;
  EXPECT_TRUE(has(s, "`gnm map link MAP --model M`")) << s;
}

TEST(ExplainNoPath, LinkedTraversalsAllDrivenOneWayNameEveryTraversal) {
  TopoMap m;
  chain(m, 0, 0, 5);
  chain(m, 1, 5, 5);
  m.addEdge({4, 5, 1.0, EdgeKind::kLinked, "gnm"});  // traversal 1 continues traversal 0
  ASSERT_FALSE(Planner(m).plan(9, 0));
  const std::string s = explainNoPath(m, 9, 0);
  EXPECT_TRUE(has(s,
                  "none of the map's traversals (traversal 0 (node 0 to node 4), traversal 1 "
                  "(node 5 to node 9)) leads from one to the other"))
      << s;
  EXPECT_TRUE(has(s, "`gnm map record --append`, driving from node 9's place to node 0's")) << s;
  EXPECT_THROW(explainNoPath(m, 9, 42), InputError);
}

TEST(WorldStart, RecordedWithTheTraversalAndComposedWithTheFirstNodesOdometry) {
  const auto dir = tempDir("world_start") / "map";
  {
    MapStore store = MapStore::create(dir, "testbot");
    RecorderOptions o;
    o.world_start = Pose2(2.0, 3.0, 1.5);
    Recorder rec(store, "testbot", 4.0, o);
    for (int i = 0; i < 8; ++i) {
      Frame f;
      f.image = placeImage({i, 0, 0}, 16);
      f.stamp = 0.25 * i;
      f.odometry = Pose2(0.1 * i, 0.0, 0.0);
      rec.addFrame(f);
    }
    rec.finish();
    // A traversal recorded without a simulator (hardware) stores none.
    Recorder hardware(store, "testbot", 4.0, RecorderOptions{});
    Frame f;
    f.image = placeImage({9, 0, 0}, 16);
    hardware.addFrame(f);
    hardware.finish();
  }
  MapStore store = MapStore::open(dir);
  const TopoMap map = store.load();
  ASSERT_EQ(map.traversals().size(), 2u);
  EXPECT_FALSE(loadWorldStart(store, map.traversals()[1]));
  const TeachStart s = teachStart(store, map);
  EXPECT_EQ(s.node, map.traversalNodes(map.traversals()[0]).front());
  ASSERT_TRUE(s.pose);
  EXPECT_NEAR(s.pose->x(), 2.0, 1e-9);
  EXPECT_NEAR(s.pose->y(), 3.0, 1e-9);
  EXPECT_NEAR(s.pose->yaw(), 1.5, 1e-9);
}

}  // namespace
}  // namespace gnm::test
