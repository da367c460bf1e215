#include "mapping/recorder.h"

#include <gtest/gtest.h>

#include "core/errors.h"
#include "tests/mapping/fake_distance_model.h"
#include "tests/support/run_gnm.h"

namespace gnm::test {
namespace {

Frame frameAt(int i, double rate, int x) {
  Frame f;
  f.image = placeImage({x, 0, 0}, 16);
  f.stamp = i / rate;
  f.odometry = Pose2(x * 0.1, 0, 0);
  f.sequence = i;
  return f;
}

TEST(Recorder, TakesANodeEveryDtWithElapsedStepEdges) {
  const auto dir = tempDir("recorder_dt") / "map";
  MapStore store = MapStore::create(dir, "testbot");
  RecorderOptions opt;
  opt.dt = 1.0;
  Recorder rec(store, "testbot", 4.0, opt);
  int nodes = 0;
  for (int i = 0; i < 10; ++i) nodes += rec.addFrame(frameAt(i, 4.0, i)) ? 1 : 0;
  EXPECT_EQ(nodes, 3);  // t = 0, 1, 2
  rec.finish();         // t = 2.25, the last frame
  const TopoMap map = MapStore::open(dir).load();
  ASSERT_EQ(map.nodeCount(), 4u);
  EXPECT_DOUBLE_EQ(map.node(1).time, 1.0);
  EXPECT_DOUBLE_EQ(map.edge(0, 1).distance, 4.0);  // 1 s at 4 Hz
  EXPECT_DOUBLE_EQ(map.edge(2, 3).distance, 1.0);
  EXPECT_EQ(map.edge(0, 1).kind, EdgeKind::kTemporal);
  EXPECT_TRUE(map.node(2).odometry->isApprox(Pose2(0.8, 0, 0)));
  EXPECT_EQ(map.traversals(), (std::vector<int>{0}));
}

TEST(Recorder, WithAModelTakesANodeWhenTheGapExceedsMaxGap) {
  const auto dir = tempDir("recorder_gap") / "map";
  MapStore store = MapStore::create(dir, "testbot");
  FakeDistanceModel model(3);
  RecorderOptions opt;
  opt.dt.reset();
  opt.max_gap = 2.5;
  Recorder rec(store, "testbot", 4.0, opt, &model);
  for (int i = 0; i < 12; ++i) rec.addFrame(frameAt(i, 4.0, i));
  const TopoMap map = MapStore::open(dir).load();
  // The gap from the last node passes 2.5 at 3 steps: nodes at x = 0, 3, 6, 9.
  ASSERT_EQ(map.nodeCount(), 4u);
  EXPECT_DOUBLE_EQ(map.edge(1, 2).distance, 3.0);
  EXPECT_EQ(map.edge(1, 2).model, "fake");
  EXPECT_EQ(model.bad_contexts, 0u);
}

TEST(Recorder, AppendAddsANewTraversal) {
  const auto dir = tempDir("recorder_append") / "map";
  {
    MapStore store = MapStore::create(dir, "testbot");
    Recorder rec(store, "testbot", 4.0, RecorderOptions{});
    for (int i = 0; i < 5; ++i) rec.addFrame(frameAt(i, 4.0, i));
    rec.finish();
  }
  {
    MapStore store = MapStore::open(dir, MapStore::Access::kWrite);
    Recorder rec(store, "otherbot", 4.0, RecorderOptions{});
    for (int i = 0; i < 5; ++i) rec.addFrame(frameAt(i, 4.0, 20 + i));
    rec.finish();
  }
  MapStore store = MapStore::open(dir);
  const TopoMap map = store.load();
  EXPECT_EQ(map.traversals(), (std::vector<int>{0, 1}));
  EXPECT_EQ(map.traversalNodes(1).size(), 2u);  // t = 0 and t = 1
  EXPECT_FALSE(map.hasEdge(map.traversalNodes(0).back(), map.traversalNodes(1).front()));
  EXPECT_EQ(store.traversals().at(1).robot, "otherbot");
  EXPECT_EQ(store.metadata().robot, "otherbot");
}

TEST(Recorder, RejectsBadOptions) {
  const auto dir = tempDir("recorder_bad") / "map";
  MapStore store = MapStore::create(dir, "testbot");
  RecorderOptions gap_without_model;
  gap_without_model.max_gap = 2.0;
  EXPECT_THROW(Recorder(store, "r", 4.0, gap_without_model), InputError);
  RecorderOptions neither;
  neither.dt.reset();
  EXPECT_THROW(Recorder(store, "r", 4.0, neither), InputError);
  store.setLocked(true);
  EXPECT_THROW(Recorder(store, "r", 4.0, RecorderOptions{}), InputError);
}

}  // namespace
}  // namespace gnm::test
