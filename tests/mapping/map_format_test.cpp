// Map format 2 (edges carry an optional relative pose) and the upgrade of format-1 maps, on a
// map recorded by the format-1 gnm (tests/data/map_format1, see tests/data/README.md).
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>

#include "core/errors.h"
#include "mapping/map_checker.h"
#include "mapping/map_editor.h"
#include "mapping/map_store.h"
#include "mapping/planner.h"
#include "mapping/sqlite_db.h"
#include "mapping/sqlite_statement.h"
#include "tests/mapping/damaged_database.h"
#include "tests/mapping/fake_distance_model.h"
#include "tests/support/run_gnm.h"

namespace gnm::test {
namespace {
namespace fs = std::filesystem;

constexpr double kTol = 1e-9;

// A copy of the format-1 map in a scratch folder (the checked-in one is never opened).
fs::path format1Map(const std::string& name) {
  const fs::path dir = tempDir(name) / "map";
  fs::copy(sourcePath("tests/data/map_format1"), dir, fs::copy_options::recursive);
  return dir;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

// What the default logger says while it lives.
class LogCapture {
 public:
  LogCapture() : previous_(spdlog::default_logger()) {
    auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(text_);
    sink->set_pattern("%v");
    spdlog::set_default_logger(std::make_shared<spdlog::logger>("map_format_test", sink));
  }
  ~LogCapture() { spdlog::set_default_logger(previous_); }
  std::string text() const { return text_.str(); }

 private:
  std::ostringstream text_;
  std::shared_ptr<spdlog::logger> previous_;
};

// The database's own view, not MapStore's.
std::string metaValue(const fs::path& dir, const std::string& key) {
  SqliteDb db(dir / "graph.sqlite", SqliteDb::Access::kReadOnly);
  SqliteStatement q(db, "SELECT value FROM metadata WHERE key = ?");
  q.bind(1, key);
  return q.step() ? q.text(0) : "(none)";
}

// Every row of every table in format 1's columns (all but the metadata the upgrade changes),
// one string per row, so that before and after can be compared whole.
std::vector<std::string> format1Rows(const fs::path& dir) {
  const std::pair<const char*, const char*> tables[] = {
      {"metadata", "key, value"},
      {"traversals", "id, robot, started, source"},
      {"nodes", "id, image, x, y, yaw, time, traversal, name"},
      {"tags", "node, tag"},
      {"edges", "source, target, distance, kind, model"},
      {"embeddings", "node, model, vector"}};
  SqliteDb db(dir / "graph.sqlite", SqliteDb::Access::kReadOnly);
  std::vector<std::string> rows;
  for (const auto& [table, columns] : tables) {
    std::string quoted;
    for (std::string rest = columns; !rest.empty();) {
      const auto comma = rest.find(", ");
      quoted +=
          std::string(quoted.empty() ? "" : " || '|' || ") + "quote(" + rest.substr(0, comma) + ")";
      rest = comma == std::string::npos ? "" : rest.substr(comma + 2);
    }
    std::string sql = std::string("SELECT '") + table + ": ' || " + quoted + " FROM " + table;
    if (std::string(table) == "metadata") sql += " WHERE key NOT IN ('format_version', 'revision')";
    SqliteStatement q(db, sql + " ORDER BY 1");
    while (q.step()) rows.push_back(q.text(0));
  }
  return rows;
}

// PRAGMA table_info(edges): name, type, notnull, default, pk of each column.
std::vector<std::string> edgeColumns(const fs::path& dir) {
  SqliteDb db(dir / "graph.sqlite", SqliteDb::Access::kReadOnly);
  SqliteStatement q(db,
                    "SELECT name || ' ' || type || ' ' || \"notnull\" || ' ' || "
                    "coalesce(dflt_value, '-') || ' ' || pk FROM pragma_table_info('edges')");
  std::vector<std::string> out;
  while (q.step()) out.push_back(q.text(0));
  return out;
}

void expectPose(const MapEdge& e, const EdgePose& want) {
  ASSERT_TRUE(e.pose) << e.from << " -> " << e.to;
  EXPECT_NEAR(e.pose->to_in_from.x(), want.to_in_from.x(), kTol);
  EXPECT_NEAR(e.pose->to_in_from.y(), want.to_in_from.y(), kTol);
  EXPECT_NEAR(e.pose->to_in_from.yaw(), want.to_in_from.yaw(), kTol);
  EXPECT_NEAR(e.pose->sd_xy, want.sd_xy, kTol);
  EXPECT_NEAR(e.pose->sd_yaw, want.sd_yaw, kTol);
}

// Writes `n` nodes of one traversal eastward, with temporal edges, through the recording path.
void recordChain(MapStore& store, int n) {
  const int t = store.beginTraversal("testbot", "record");
  NodeId prev = -1;
  for (int i = 0; i < n; ++i) {
    MapNode node;
    node.odometry = Pose2(i * 0.5, 0.0, 0.0);
    node.time = i;
    node.traversal = t;
    std::optional<MapEdge> e;
    if (prev >= 0) e = MapEdge{prev, -1, 4.0, EdgeKind::kTemporal, "", std::nullopt};
    prev = store.appendNode(node, placeImage({i, 0, 0}, 16), e);
  }
}

TEST(MapStoreFormat, EdgePosesRoundTripAndEdgesWithoutOneStayWithout) {
  const auto dir = tempDir("format_roundtrip") / "map";
  const EdgePose there{Pose2(1.25, -0.375, 2.5), 0.125, 0.0625};
  const EdgePose appended{Pose2(-0.1, 0.2, -3.0), 0.3, 0.01};
  {
    MapStore store = MapStore::create(dir, "testbot");
    recordChain(store, 3);
    // The recording path writes a pose too.
    MapNode node;
    node.traversal = 0;
    node.time = 3;
    store.appendNode(node, placeImage({3, 0, 0}, 16),
                     MapEdge{2, -1, 2.0, EdgeKind::kLinked, "m", appended});
    TopoMap map = store.load();
    map.addEdge({0, 2, 1.5, EdgeKind::kLinked, "fake", there});
    map.addEdge({2, 0, 7.5, EdgeKind::kManual, "", std::nullopt});
    store.save(map);
  }
  {
    MapStore store = MapStore::open(dir);
    EXPECT_EQ(store.metadata().format_version, 2);
    const TopoMap map = store.load();
    expectPose(map.edge(0, 2), there);
    expectPose(map.edge(2, 3), appended);
    EXPECT_FALSE(map.edge(2, 0).pose);
    EXPECT_FALSE(map.edge(0, 1).pose);
    EXPECT_EQ(map.edge(0, 2).model, "fake");
  }
  // Replacing an edge replaces its pose, both ways.
  {
    MapStore store = MapStore::open(dir, MapStore::Access::kWrite);
    TopoMap map = store.load();
    map.setEdge({0, 2, 1.5, EdgeKind::kLinked, "fake", std::nullopt});
    map.setEdge({2, 0, 7.5, EdgeKind::kManual, "", there});
    store.save(map);
  }
  const TopoMap map = MapStore::open(dir).load();
  EXPECT_FALSE(map.edge(0, 2).pose);
  expectPose(map.edge(2, 0), there);
}

TEST(MapStoreFormat, APoseMustBeFiniteWithNonNegativeDeviations) {
  TopoMap map;
  for (NodeId id : {0, 1}) {
    MapNode n;
    n.id = id;
    map.addNode(n);
  }
  const double nan = std::nan("");
  for (const EdgePose& bad :
       {EdgePose{Pose2(nan, 0, 0), 0.1, 0.1}, EdgePose{Pose2(0, 0, 0), -0.1, 0.1},
        EdgePose{Pose2(0, 0, 0), 0.1, INFINITY}}) {
    EXPECT_THROW(map.addEdge({0, 1, 1.0, EdgeKind::kLinked, "", bad}), InputError);
    EXPECT_FALSE(map.hasEdge(0, 1));
  }
  map.addEdge({0, 1, 1.0, EdgeKind::kLinked, "", std::nullopt});
  EXPECT_THROW(map.setEdge({0, 1, 1.0, EdgeKind::kLinked, "", EdgePose{Pose2(), -1, 0}}),
               InputError);
  EXPECT_FALSE(map.edge(0, 1).pose);
}

// A planned route reports the poses of the edges it takes (the taught path follows them), and
// the editor shows them.
TEST(MapStoreFormat, PlannedPathsAndTheEditorShowEdgePoses) {
  const auto dir = tempDir("format_plan") / "map";
  const EdgePose pose{Pose2(0.5, -0.25, 0.2), 0.1, 0.05};
  MapStore store = MapStore::create(dir, "testbot");
  recordChain(store, 3);
  {
    TopoMap map = store.load();
    map.setEdge({1, 2, 4.0, EdgeKind::kLinked, "m", pose});
    store.save(map);
  }
  const auto path = Planner(store.load()).plan(0, 2);
  ASSERT_TRUE(path);
  ASSERT_EQ(path->edges.size(), 2u);
  EXPECT_FALSE(path->edges[0].pose);
  expectPose(path->edges[1], pose);
  Planner replanned(store.load());
  replanned.setEdge({1, 2, 1.0, EdgeKind::kLinked, "m", std::nullopt});
  EXPECT_FALSE(replanned.plan(0, 2)->edges[1].pose);

  std::ostringstream out;
  MapEditor editor(store, out, {});
  editor.execute("list edges");
  EXPECT_NE(out.str().find("1 -> 2  4.00  linked  m  pose 0.50,-0.25,0.20 sd 0.10,0.05"),
            std::string::npos)
      << out.str();
  EXPECT_NE(out.str().find("0 -> 1  4.00  temporal\n"), std::string::npos) << out.str();
}

// The checked-in map is what the format-1 gnm recorded; if this fails, the fixture changed.
TEST(MapStoreFormat, TheFixtureIsAFormat1Map) {
  const auto dir = format1Map("format_fixture");
  EXPECT_EQ(metaValue(dir, "format_version"), "1");
  EXPECT_EQ(edgeColumns(dir).size(), 5u);
  EXPECT_EQ(format1Rows(dir).size(), 8u + 2u + 4u + 2u + 3u);  // metadata .. edges, no embeddings
}

TEST(MapStoreFormat, ReadingAFormat1MapLeavesItAsItIs) {
  const auto dir = format1Map("format_read");
  const auto before = format1Rows(dir);
  LogCapture log;
  {
    MapStore store = MapStore::open(dir);
    EXPECT_EQ(store.metadata().format_version, 1);
    const TopoMap map = store.load();
    EXPECT_EQ(map.nodeCount(), 4u);
    ASSERT_EQ(map.edgeCount(), 3u);
    for (const auto& [key, e] : map.edges()) EXPECT_FALSE(e.pose);
    EXPECT_EQ(map.edge(2, 3).model, "gnm_sim");
  }
  EXPECT_EQ(metaValue(dir, "format_version"), "1");
  EXPECT_EQ(metaValue(dir, "revision"), "7");
  EXPECT_EQ(edgeColumns(dir).size(), 5u);
  EXPECT_EQ(format1Rows(dir), before);
  EXPECT_EQ(log.text(), "");
}

TEST(MapStoreFormat, OpeningAFormat1MapForWritingUpgradesItOnce) {
  const auto dir = format1Map("format_upgrade");
  const auto before = format1Rows(dir);
  {
    LogCapture log;
    MapStore store = MapStore::open(dir, MapStore::Access::kWrite);
    EXPECT_EQ(store.metadata().format_version, 2);
    EXPECT_EQ(store.metadata().revision, 8);
    const std::string said = log.text();
    EXPECT_NE(said.find((dir / "graph.sqlite").string() + ": upgraded the map from format 1 -> 2"),
              std::string::npos)
        << said;
    EXPECT_EQ(std::count(said.begin(), said.end(), '\n'), 1) << said;
  }
  EXPECT_EQ(metaValue(dir, "format_version"), "2");
  EXPECT_EQ(metaValue(dir, "revision"), "8");
  // Every row is still there, unchanged; the edges gained the columns a new map has.
  EXPECT_EQ(format1Rows(dir), before);
  const auto fresh = tempDir("format_fresh") / "map";
  { MapStore::create(fresh, "r"); }
  EXPECT_EQ(edgeColumns(dir), edgeColumns(fresh));
  {
    SqliteDb db(dir / "graph.sqlite", SqliteDb::Access::kReadWrite);
    EXPECT_ANY_THROW(db.exec("UPDATE edges SET pose_x = 1 WHERE source = 0"));  // all or none
  }
  EXPECT_TRUE(checkMap(dir, false).clean());

  // What the map holds, through MapStore.
  {
    LogCapture log;
    MapStore store = MapStore::open(dir, MapStore::Access::kWrite);
    EXPECT_EQ(log.text(), "");  // nothing more to do
    EXPECT_EQ(store.metadata().revision, 8);
    EXPECT_EQ(store.metadata().robot, "locobot");
    EXPECT_EQ(store.metadata().created, "2026-12-22T08:07:54Z");
    EXPECT_EQ(store.traversals().size(), 2u);
    EXPECT_EQ(store.nextNodeId(), 4);
    TopoMap map = store.load();
    ASSERT_EQ(map.nodeCount(), 4u);
    EXPECT_EQ(map.node(0).name, "dock");
    EXPECT_TRUE(map.node(0).hasTag("start"));
    EXPECT_TRUE(map.node(3).hasTag("door"));
    ASSERT_TRUE(map.node(3).odometry);
    EXPECT_NEAR(map.node(3).odometry->x(), 0.162321093517377, kTol);
    EXPECT_EQ(map.node(3).traversal, 1);
    ASSERT_EQ(map.edgeCount(), 3u);
    for (const auto& [key, e] : map.edges()) EXPECT_FALSE(e.pose);
    EXPECT_EQ(map.edge(1, 2).kind, EdgeKind::kManual);
    EXPECT_DOUBLE_EQ(map.edge(1, 2).distance, 4.5);
    EXPECT_EQ(map.edge(2, 3).model, "gnm_sim");
    EXPECT_NEAR(map.edge(2, 3).distance, 12.4793758392334, kTol);
    // The link between the traversals gets a pose; it is kept.
    map.setEdge({1, 2, 4.5, EdgeKind::kManual, "", EdgePose{Pose2(0.25, 0.5, -0.75), 0.2, 0.1}});
    store.save(map);
  }
  const TopoMap map = MapStore::open(dir).load();
  expectPose(map.edge(1, 2), EdgePose{Pose2(0.25, 0.5, -0.75), 0.2, 0.1});
  EXPECT_FALSE(map.edge(0, 1).pose);
}

TEST(MapStoreFormat, RefusesANewerFormatNamingIt) {
  const auto dir = format1Map("format_newer");
  {
    SqliteDb db(dir / "graph.sqlite", SqliteDb::Access::kReadWrite);
    db.exec("UPDATE metadata SET value = '3' WHERE key = 'format_version'");
  }
  for (auto access : {MapStore::Access::kRead, MapStore::Access::kWrite}) {
    const std::string e = errorOf([&] { MapStore::open(dir, access); });
    EXPECT_NE(e.find((dir / "graph.sqlite").string() +
                     ": metadata.format_version: the map is format 3, newer than this gnm reads "
                     "(up to 2)"),
              std::string::npos)
        << e;
  }
  EXPECT_EQ(metaValue(dir, "format_version"), "3");
  EXPECT_EQ(edgeColumns(dir).size(), 5u);
}

// `map check --repair` rebuilds a damaged database in this gnm's schema: the poses of a format-2
// map survive, and a format-1 one comes out as format 2.
TEST(MapStoreFormat, ARepairRebuildKeepsPosesAndUpgrades) {
  const EdgePose pose{Pose2(1.0, 2.0, 0.5), 0.25, 0.125};
  const auto v2 = tempDir("format_repair") / "map";
  {
    MapStore store = MapStore::create(v2, "r");
    recordChain(store, 2);
    TopoMap map = store.load();
    map.addEdge({1, 0, 3.0, EdgeKind::kLinked, "m", pose});
    store.save(map);
  }
  smashTable(v2, "embeddings");
  MapCheckReport r = checkMap(v2, true);
  ASSERT_TRUE(r.readable) << r.problem;
  EXPECT_FALSE(r.salvage.empty());
  expectPose(MapStore::open(v2).load().edge(1, 0), pose);

  const auto v1 = format1Map("format_repair_v1");
  const auto before = format1Rows(v1);
  smashTable(v1, "embeddings");  // opens: upgraded by the repair's writer before it is rebuilt
  r = checkMap(v1, true);
  ASSERT_TRUE(r.readable) << r.problem;
  EXPECT_FALSE(r.salvage.empty());
  EXPECT_EQ(metaValue(v1, "format_version"), "2");
  EXPECT_EQ(edgeColumns(v1), edgeColumns(v2));
  EXPECT_EQ(MapStore::open(v1).load().edgeCount(), 3u);
  EXPECT_EQ(format1Rows(v1), before);

  // A format-1 database that does not open at all is rebuilt from its edges without poses.
  const auto unreadable = format1Map("format_repair_unreadable");
  smashTable(unreadable, "metadata");
  EXPECT_THROW(MapStore::open(unreadable, MapStore::Access::kWrite), InputError);
  r = checkMap(unreadable, true);
  ASSERT_TRUE(r.readable) << r.problem;
  EXPECT_NE(r.salvage.find("edges 3"), std::string::npos) << r.salvage;
  EXPECT_EQ(metaValue(unreadable, "format_version"), "2");
  EXPECT_EQ(edgeColumns(unreadable), edgeColumns(v2));
  const TopoMap map = MapStore::open(unreadable).load();
  ASSERT_EQ(map.edgeCount(), 3u);
  for (const auto& [key, e] : map.edges()) EXPECT_FALSE(e.pose);
}

}  // namespace
}  // namespace gnm::test
