#include "mapping/map_store.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/errors.h"
#include "mapping/sqlite_db.h"
#include "tests/mapping/fake_distance_model.h"
#include "tests/support/run_gnm.h"

namespace gnm::test {
namespace {
namespace fs = std::filesystem;

// Writes `n` nodes of one traversal eastward, with temporal edges, through the recording path.
void recordChain(MapStore& store, int n, const std::string& robot = "testbot") {
  const int t = store.beginTraversal(robot, "record");
  NodeId prev = -1;
  for (int i = 0; i < n; ++i) {
    MapNode node;
    node.id = store.nextNodeId();
    node.image = store.writeImage(node.id, placeImage({i, 0, 0}, 16));
    node.odometry = Pose2(i * 0.5, 0.0, 0.1 * i);
    node.time = i;
    node.traversal = t;
    std::optional<MapEdge> e;
    if (prev >= 0) e = MapEdge{prev, node.id, 4.0, EdgeKind::kTemporal, ""};
    store.appendNode(node, e);
    prev = node.id;
  }
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(MapStore, CreatesAndRoundTripsEverything) {
  const auto dir = tempDir("store_roundtrip") / "map";
  {
    MapStore store = MapStore::create(dir, "testbot");
    recordChain(store, 3);
  }
  ASSERT_TRUE(fs::exists(dir / "images" / "000002.png"));
  {
    MapStore store = MapStore::open(dir, MapStore::Access::kWrite);
    EXPECT_EQ(store.metadata().format_version, MapStore::kFormatVersion);
    EXPECT_EQ(store.metadata().robot, "testbot");
    EXPECT_FALSE(store.metadata().created.empty());
    TopoMap map = store.load();
    ASSERT_EQ(map.nodeCount(), 3u);
    ASSERT_EQ(map.edgeCount(), 2u);
    EXPECT_TRUE(map.node(2).odometry->isApprox(Pose2(1.0, 0.0, 0.2)));
    map.setName(1, "door");
    map.addTag(1, "narrow");
    map.addTag(1, "dark");
    map.setOdometry(0, std::nullopt);
    map.addEdge({2, 0, 7.5, EdgeKind::kManual, ""});
    map.addEdge({0, 2, 1.5, EdgeKind::kLinked, "fake"});
    store.save(map);
  }
  MapStore store = MapStore::open(dir);
  const TopoMap map = store.load();
  EXPECT_EQ(map.node(1).name, "door");
  EXPECT_EQ(map.node(1).tags.size(), 2u);
  EXPECT_TRUE(map.node(1).hasTag("narrow"));
  EXPECT_FALSE(map.node(0).odometry);
  EXPECT_EQ(map.edge(2, 0).kind, EdgeKind::kManual);
  EXPECT_EQ(map.edge(0, 2).model, "fake");
  EXPECT_DOUBLE_EQ(map.edge(0, 2).distance, 1.5);
  EXPECT_EQ(store.traversals().size(), 1u);
  EXPECT_EQ(store.traversals()[0].robot, "testbot");
}

TEST(MapStore, RefusesToCreateOverAnExistingMap) {
  const auto dir = tempDir("store_exists") / "map";
  MapStore::create(dir, "r");
  EXPECT_NE(errorOf([&] { MapStore::create(dir, "r"); }).find("already exists"), std::string::npos);
}

TEST(MapStore, SaveDropsRemovedNodesAndTheirImages) {
  const auto dir = tempDir("store_delete") / "map";
  MapStore store = MapStore::create(dir, "r");
  recordChain(store, 3);
  TopoMap map = store.load();
  map.removeNode(1);
  store.save(map);
  EXPECT_FALSE(fs::exists(dir / "images" / "000001.png"));
  EXPECT_TRUE(fs::exists(dir / "images" / "000002.png"));
  EXPECT_EQ(MapStore::open(dir).load().nodeCount(), 2u);
}

TEST(MapStore, RefusesNewerFormatVersions) {
  const auto dir = tempDir("store_newer") / "map";
  { MapStore::create(dir, "r"); }
  {
    SqliteDb db(dir / "graph.sqlite", SqliteDb::Access::kReadWrite);
    db.exec("UPDATE metadata SET value = '99' WHERE key = 'format_version'");
  }
  const std::string e = errorOf([&] { MapStore::open(dir); });
  EXPECT_NE(e.find("format 99, newer than this gnm reads"), std::string::npos) << e;
  EXPECT_NE(e.find("graph.sqlite"), std::string::npos) << e;
}

TEST(MapStore, ReportsACorruptDatabase) {
  const auto dir = tempDir("store_corrupt") / "map";
  { MapStore::create(dir, "r"); }
  std::ofstream(dir / "graph.sqlite", std::ios::trunc) << std::string(8192, 'x');
  const std::string e = errorOf([&] { MapStore::open(dir); });
  EXPECT_NE(e.find("corrupt"), std::string::npos) << e;
}

TEST(MapStore, ReportsAFolderThatIsNotAMap) {
  const auto dir = tempDir("store_not_a_map");
  EXPECT_NE(errorOf([&] { MapStore::open(dir); }).find("not a gnm map"), std::string::npos);
  EXPECT_NE(errorOf([&] { MapStore::open(dir / "nope"); }).find("no such map directory"),
            std::string::npos);
  {
    SqliteDb db(dir / "graph.sqlite", SqliteDb::Access::kCreate);
    db.exec("CREATE TABLE other (a)");
  }
  EXPECT_NE(errorOf([&] { MapStore::open(dir); }).find("no metadata table"), std::string::npos);
}

TEST(MapStore, ReportsMissingImages) {
  const auto dir = tempDir("store_missing_image") / "map";
  {
    MapStore store = MapStore::create(dir, "r");
    recordChain(store, 3);
  }
  fs::remove(dir / "images" / "000001.png");
  const std::string e = errorOf([&] { MapStore::open(dir); });
  EXPECT_NE(e.find("000001.png (node 1)"), std::string::npos) << e;
  EXPECT_NE(e.find("map check --repair"), std::string::npos) << e;
  EXPECT_NO_THROW(MapStore::open(dir, {MapStore::Access::kRead, false}));
}

TEST(MapStore, LockedMapsRefuseEditsUntilUnlocked) {
  const auto dir = tempDir("store_locked") / "map";
  {
    MapStore store = MapStore::create(dir, "r");
    recordChain(store, 2);
    store.setLocked(true);
  }
  MapStore store = MapStore::open(dir, MapStore::Access::kWrite);
  EXPECT_FALSE(store.writable());
  TopoMap map = store.load();
  const std::string e = errorOf([&] { store.save(map); });
  EXPECT_NE(e.find("read-only (locked"), std::string::npos) << e;
  EXPECT_THROW(store.beginTraversal("r", "record"), InputError);
  store.setLocked(false);
  EXPECT_TRUE(store.writable());
  map = store.load();
  EXPECT_NO_THROW(store.save(map));
  MapStore reader = MapStore::open(dir);
  EXPECT_NE(errorOf([&] { reader.save(map); }).find("opened for reading"), std::string::npos);
}

TEST(MapStore, ReadersSeeARecordingGrowAndSaveDetectsConcurrentWrites) {
  const auto dir = tempDir("store_concurrent") / "map";
  MapStore writer = MapStore::create(dir, "r");
  recordChain(writer, 2);
  MapStore reader = MapStore::open(dir);
  EXPECT_EQ(reader.load().nodeCount(), 2u);
  MapStore editor = MapStore::open(dir, MapStore::Access::kWrite);
  TopoMap snapshot = editor.load();
  recordChain(writer, 2);  // a second traversal appended meanwhile
  EXPECT_EQ(reader.load().nodeCount(), 4u);
  snapshot.setName(0, "start");
  const std::string e = errorOf([&] { editor.save(snapshot); });
  EXPECT_NE(e.find("changed by another process"), std::string::npos) << e;
  EXPECT_EQ(MapStore::open(dir).load().nodeCount(), 4u);  // nothing lost
}

TEST(MapStore, EmbeddingsPersistPerModelAndFollowTheirNodes) {
  const auto dir = tempDir("store_embeddings") / "map";
  MapStore store = MapStore::create(dir, "r");
  recordChain(store, 3);
  store.saveEmbeddings("m", {{0, {1, 2, 3}}, {1, {4, 5, 6}}, {42, {7}}});
  auto e = store.loadEmbeddings("m");
  ASSERT_EQ(e.size(), 2u);  // node 42 does not exist
  EXPECT_EQ(e[1], (std::vector<float>{4, 5, 6}));
  EXPECT_TRUE(store.loadEmbeddings("other").empty());
  TopoMap map = store.load();
  map.removeNode(0);
  store.save(map);
  EXPECT_EQ(store.loadEmbeddings("m").size(), 1u);
}

}  // namespace
}  // namespace gnm::test
