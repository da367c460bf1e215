#include "mapping/map_store.h"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "core/errors.h"
#include "mapping/map_checker.h"
#include "mapping/map_lock.h"
#include "mapping/sqlite_db.h"
#include "mapping/sqlite_statement.h"
#include "tests/mapping/damaged_database.h"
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
    node.odometry = Pose2(i * 0.5, 0.0, 0.1 * i);
    node.time = i;
    node.traversal = t;
    std::optional<MapEdge> e;
    if (prev >= 0) e = MapEdge{prev, -1, 4.0, EdgeKind::kTemporal, ""};
    prev = store.appendNode(node, placeImage({i, 0, 0}, 16), e);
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
  EXPECT_NE(e.find("damaged"), std::string::npos) << e;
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
  TopoMap snapshot = writer.load();
  {
    // A writer that takes no lock (an older gnm, a hand-made script) changes the map meanwhile.
    SqliteDb other(dir / "graph.sqlite", SqliteDb::Access::kReadWrite);
    other.exec("UPDATE metadata SET value = CAST(value AS INTEGER) + 1 WHERE key = 'revision'");
  }
  recordChain(writer, 2);  // a second traversal appended meanwhile
  EXPECT_EQ(reader.load().nodeCount(), 4u);
  snapshot.setName(0, "start");
  const std::string e = errorOf([&] { writer.save(snapshot); });
  EXPECT_NE(e.find("changed by another process"), std::string::npos) << e;
  EXPECT_EQ(MapStore::open(dir).load().nodeCount(), 4u);  // nothing lost
}

// Issue 20, finding 1: two writers at once corrupted a map. A second writer is refused, naming
// the first; readers keep working; the lock goes with the store.
TEST(MapStore, OneWriterAtATimeNamingTheHolder) {
  const auto dir = tempDir("store_one_writer") / "map";
  std::optional<MapStore> writer = MapStore::create(dir, "r");
  recordChain(*writer, 2);
  const std::string e = errorOf([&] { MapStore::open(dir, MapStore::Access::kWrite); });
  EXPECT_NE(e.find("another gnm is writing this map"), std::string::npos) << e;
  EXPECT_NE(e.find("pid " + std::to_string(::getpid())), std::string::npos) << e;
  EXPECT_NE(e.find("gnm_mapping_tests"), std::string::npos) << e;  // the holder's command
  EXPECT_NE(MapWriterLock::holder(dir).find("pid "), std::string::npos);
  EXPECT_NO_THROW(MapStore::open(dir).load());  // readers are not refused
  recordChain(*writer, 1);
  writer.reset();
  EXPECT_EQ(MapWriterLock::holder(dir), "");
  EXPECT_NO_THROW(MapStore::open(dir, MapStore::Access::kWrite));
  // A second creator of a new map waits for nobody either: refused while the first holds it.
  const auto fresh = dir.parent_path() / "fresh";
  MapStore first = MapStore::create(fresh, "r");
  EXPECT_THROW(MapStore::create(fresh, "r"), InputError);
}

// Issue 20, finding 1: a frame was renamed over another node's image. Ids are allocated in the
// write transaction and never reused, and an image never replaces a file that is there.
TEST(MapStore, ImageNamesNeverCollide) {
  const auto dir = tempDir("store_names") / "map";
  MapStore store = MapStore::create(dir, "r");
  recordChain(store, 3);
  // A frame a killed recorder wrote under the next id but never committed.
  const cv::Mat stray = placeImage({9, 9, 1}, 16);
  cv::imwrite((dir / "images" / "000003.png").string(), stray);
  const int t = store.beginTraversal("r", "record");
  MapNode n;
  n.traversal = t;
  const NodeId id = store.appendNode(n, placeImage({5, 0, 0}, 16));
  EXPECT_EQ(id, 3);
  TopoMap map = store.load();
  EXPECT_EQ(map.node(3).image, "images/000003-1.png");
  EXPECT_EQ(cv::norm(cv::imread((dir / "images" / "000003.png").string()), stray), 0.0);
  // Deleting the newest node does not hand its id (and its image's name) out again.
  map.removeNode(3);
  store.save(map);
  EXPECT_EQ(store.appendNode(n, placeImage({6, 0, 0}, 16)), 4);
  EXPECT_THROW(store.writeImage(0, stray), InputError);  // images/000000.png is there
}

// A failed append (here a foreign key) leaves neither a row nor a file behind.
TEST(MapStore, AFailedAppendLeavesNothingBehind) {
  const auto dir = tempDir("store_failed_append") / "map";
  MapStore store = MapStore::create(dir, "r");
  recordChain(store, 2);
  MapNode n;
  n.traversal = 0;
  EXPECT_ANY_THROW(store.appendNode(n, placeImage({1, 1, 0}, 16),
                                    MapEdge{77, -1, 1.0, EdgeKind::kTemporal, ""}));
  EXPECT_EQ(store.load().nodeCount(), 2u);
  std::size_t files = 0;
  for (const auto& f : fs::directory_iterator(dir / "images")) files += f.is_regular_file();
  EXPECT_EQ(files, 2u);
}

// Issue 20, finding 3: a recording killed before its first node left a folder nothing accepted.
TEST(MapStore, AnUnfinishedMapIsNamedAndReused) {
  const auto dir = tempDir("store_unfinished") / "map";
  fs::create_directories(dir / "images");
  writeFile(dir / "graph.sqlite.new", "half a database");
  writeFile(dir / "writer.lock", "pid 1: gnm map record");
  EXPECT_TRUE(MapStore::isUnfinished(dir));
  const std::string e = errorOf([&] { MapStore::open(dir); });
  EXPECT_NE(e.find("an unfinished map"), std::string::npos) << e;
  EXPECT_NE(e.find("--repair` clears it"), std::string::npos) << e;
  {
    MapStore store = MapStore::create(dir, "r");  // reused
    recordChain(store, 1);
  }
  EXPECT_EQ(MapStore::open(dir).load().nodeCount(), 1u);
  EXPECT_FALSE(fs::exists(dir / "graph.sqlite.new"));
  // A folder with anything else in it is not taken for one.
  const auto other = dir.parent_path() / "other";
  fs::create_directories(other / "images");
  writeFile(other / "notes.txt", "mine");
  EXPECT_FALSE(MapStore::isUnfinished(other));
}

// Issue 20, finding 3: a hot journal read as "the map is read-only". It is rolled back on open.
TEST(MapStore, RollsBackAHotJournalOnOpen) {
  const auto dir = tempDir("store_hot_journal") / "map";
  {
    MapStore store = MapStore::create(dir, "r");
    recordChain(store, 3);
  }
  {
    SqliteDb db(dir / "graph.sqlite", SqliteDb::Access::kReadWrite);
    db.exec("PRAGMA journal_mode = DELETE");
  }
  const pid_t pid = fork();
  if (pid == 0) {
    // A writer killed mid-transaction after its changes spilled into the file.
    sqlite3* db = nullptr;
    sqlite3_open((dir / "graph.sqlite").c_str(), &db);
    sqlite3_exec(db, "PRAGMA cache_size = 1; BEGIN; DELETE FROM edges;", nullptr, nullptr, nullptr);
    for (int i = 0; i < 2000; ++i)
      sqlite3_exec(db, "INSERT INTO embeddings VALUES (0, hex(randomblob(8)), randomblob(200))",
                   nullptr, nullptr, nullptr);
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(fs::exists(dir / "graph.sqlite-journal"));
  MapStore store = MapStore::open(dir);
  const TopoMap map = store.load();
  EXPECT_EQ(map.nodeCount(), 3u);
  EXPECT_EQ(map.edgeCount(), 2u);  // the killed transaction's DELETE is undone
  EXPECT_TRUE(store.loadEmbeddings("").empty());
}

// Issue 20, finding 4: a damaged database opened silently everywhere but `map check`.
TEST(MapStore, RefusesADamagedDatabaseOnOpen) {
  const auto dir = tempDir("store_damaged") / "map";
  {
    MapStore store = MapStore::create(dir, "r");
    recordChain(store, 30);
  }
  smashTable(dir, "edges");
  for (auto access : {MapStore::Access::kRead, MapStore::Access::kWrite}) {
    const std::string e = errorOf([&] { MapStore::open(dir, access); });
    EXPECT_NE(e.find("graph.sqlite: the map database is damaged"), std::string::npos) << e;
    EXPECT_NE(e.find("--repair` saves what it can read"), std::string::npos) << e;
  }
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

// Found by fuzz/map_database_fuzz.cpp: a schema format SQLite cannot read ("unsupported file
// format") and a revision that is not an integer ended gnm with exit 1 (and escaped checkMap).
// Both are a damaged map: InputError naming it, and a report from map check.
TEST(MapStore, ForeignFormatsAndBadMetadataAreDamageNotCrashes) {
  const auto dir = tempDir("store_foreign") / "map";
  {
    MapStore store = MapStore::create(dir, "r");
    recordChain(store, 2);
  }
  {
    SqliteDb db(dir / "graph.sqlite", SqliteDb::Access::kReadWrite);
    db.exec("UPDATE metadata SET value = 'abc' WHERE key = 'revision'");
  }
  std::string e = errorOf([&] { MapStore::open(dir); });
  EXPECT_NE(e.find("metadata.revision: expected an integer"), std::string::npos) << e;
  {
    std::fstream f(dir / "graph.sqlite", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(44);  // the schema format number, big-endian: 1-4 are SQLite's
    const char five[4] = {0, 0, 0, 5};
    f.write(five, 4);
  }
  e = errorOf([&] { MapStore::open(dir); });
  EXPECT_NE(e.find("not a map database this SQLite can read"), std::string::npos) << e;
  MapCheckReport r;
  EXPECT_NO_THROW(r = checkMap(dir, false));
  EXPECT_FALSE(r.readable);
}

}  // namespace
}  // namespace gnm::test
