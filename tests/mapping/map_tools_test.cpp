// map check, the authors' topomap folders, the map picture and the editor's commands.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "core/errors.h"
#include "mapping/map_checker.h"
#include "mapping/map_editor.h"
#include "mapping/map_renderer.h"
#include "mapping/map_store.h"
#include "mapping/planner.h"
#include "mapping/sqlite_db.h"
#include "mapping/sqlite_statement.h"
#include "mapping/topomap_folder.h"
#include "tests/mapping/fake_distance_model.h"
#include "tests/support/run_gnm.h"

namespace gnm::test {
namespace {
namespace fs = std::filesystem;

fs::path makeTopomap(const std::string& name, int n) {
  const auto dir = tempDir(name) / "topomap";
  fs::create_directories(dir);
  for (int i = 0; i < n; ++i)
    cv::imwrite((dir / (std::to_string(i) + ".png")).string(), placeImage({i, 0, 0}, 16));
  return dir;
}

TEST(TopomapFolder, ImportsAChainAndExportsItBack) {
  const auto src = makeTopomap("topomap_roundtrip", 12);
  const auto map_dir = src.parent_path() / "map";
  EXPECT_EQ(importTopomap(src, map_dir, {}), 12u);
  MapStore store = MapStore::open(map_dir);
  const TopoMap map = store.load();
  ASSERT_EQ(map.nodeCount(), 12u);
  ASSERT_EQ(map.edgeCount(), 11u);
  EXPECT_DOUBLE_EQ(map.edge(3, 4).distance, 4.0);  // 1 s at 4 Hz
  EXPECT_FALSE(map.node(3).odometry);
  EXPECT_DOUBLE_EQ(map.node(3).time, 3.0);
  EXPECT_EQ(store.traversals().at(0).source, "import");
  NodeImages images(map_dir);
  const auto out = src.parent_path() / "exported";
  exportTopomap(map, images, map.traversalNodes(0), out);
  for (int i = 0; i < 12; ++i) {
    const cv::Mat a = cv::imread((src / (std::to_string(i) + ".png")).string());
    const cv::Mat b = cv::imread((out / (std::to_string(i) + ".png")).string());
    ASSERT_FALSE(b.empty()) << i;
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << i;
  }
  EXPECT_THROW(exportTopomap(map, images, map.traversalNodes(0), out), InputError);  // not empty
}

TEST(TopomapFolder, RejectsGapsAndStrayNamesAndLeavesNothingBehind) {
  const auto src = makeTopomap("topomap_bad", 4);
  fs::remove(src / "2.png");
  const auto map_dir = src.parent_path() / "map";
  try {
    importTopomap(src, map_dir, {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("2.png is missing"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(map_dir));
  cv::imwrite((src / "2.png").string(), placeImage({2, 0, 0}));
  cv::imwrite((src / "goal.png").string(), placeImage({2, 0, 0}));
  EXPECT_THROW(importTopomap(src, map_dir, {}), InputError);
  fs::remove(src / "goal.png");
  std::ofstream(src / "3.png", std::ios::trunc) << "not a png";
  EXPECT_THROW(importTopomap(src, map_dir, {}), InputError);
  EXPECT_FALSE(fs::exists(map_dir));
}

TEST(MapChecker, ReportsAndRepairsDanglingRowsOnly) {
  const auto src = makeTopomap("check_repair", 6);
  const auto dir = src.parent_path() / "map";
  importTopomap(src, dir, {});
  EXPECT_TRUE(checkMap(dir, false).clean());
  fs::remove(dir / "images" / "000002.png");
  std::ofstream(dir / "images" / "000009.png.tmp") << "half a frame";
  cv::imwrite((dir / "images" / "000042.png").string(), placeImage({1, 1, 1}));
  {
    SqliteDb db(dir / "graph.sqlite", SqliteDb::Access::kReadWrite);  // foreign keys off
    db.exec("INSERT INTO edges (source, target, distance, kind) VALUES (4, 77, 1.0, 'manual')");
    db.exec("INSERT INTO tags (node, tag) VALUES (88, 'lost')");
  }
  MapCheckReport r = checkMap(dir, false);
  EXPECT_FALSE(r.clean());
  ASSERT_EQ(r.bad_images.size(), 1u);
  EXPECT_EQ(r.bad_images[0].first, 2);
  EXPECT_EQ(r.dangling_edges.size(), 1u);
  EXPECT_EQ(r.dangling_tags, 1u);
  EXPECT_EQ(r.partial_images, (std::vector<std::string>{"images/000009.png.tmp"}));
  EXPECT_EQ(r.orphan_images, (std::vector<std::string>{"images/000042.png"}));
  EXPECT_FALSE(r.repaired);
  EXPECT_THROW(MapStore::open(dir), InputError);  // missing image

  r = checkMap(dir, true);
  EXPECT_TRUE(r.repaired);
  EXPECT_GE(r.rows_removed, 3u);
  EXPECT_EQ(r.files_removed, 1u);
  r = checkMap(dir, false);
  EXPECT_TRUE(r.clean()) << r.summary();
  EXPECT_EQ(r.nodes, 5u);
  EXPECT_EQ(r.components, 1u);  // 1 -> 3 bridges the chain where node 2 was
  EXPECT_TRUE(fs::exists(dir / "images" / "000042.png"));  // unreferenced images are kept
  EXPECT_NO_THROW(MapStore::open(dir).load());
}

TEST(MapChecker, SaysWhenTheDatabaseIsUnreadable) {
  const auto dir = tempDir("check_corrupt") / "map";
  { MapStore::create(dir, "r"); }
  std::ofstream(dir / "graph.sqlite", std::ios::trunc) << std::string(4096, 'z');
  MapCheckReport r = checkMap(dir, false);
  EXPECT_FALSE(r.readable);
  EXPECT_NE(r.problem.find("damaged"), std::string::npos) << r.problem;
  EXPECT_NE(r.problem.find("--repair"), std::string::npos) << r.problem;
  // Issue 20, finding 3: --repair failed and was still recommended. Now it says it cannot, and
  // points nowhere.
  r = checkMap(dir, true);
  EXPECT_FALSE(r.readable);
  EXPECT_NE(r.problem.find("damaged beyond repair"), std::string::npos) << r.problem;
  EXPECT_EQ(r.problem.find("--repair"), std::string::npos) << r.problem;
  EXPECT_TRUE(fs::exists(dir / "graph.sqlite"));  // nothing changed
}

// Issue 20, finding 3: a truncated node PNG passed check and --repair while link and navigate
// failed on it. Check decodes every image; --repair moves the bad one to quarantine/, drops its
// node and reconnects its neighbours, so the map opens and plans afterwards.
TEST(MapChecker, DecodesEveryImageAndQuarantinesWhatItCannotFix) {
  const auto src = makeTopomap("check_truncated", 6);
  const auto dir = src.parent_path() / "map";
  importTopomap(src, dir, {});
  const auto victim = dir / "images" / "000003.png";
  fs::resize_file(victim, fs::file_size(victim) / 2);  // signature intact, data cut
  MapCheckReport r = checkMap(dir, false);
  ASSERT_EQ(r.bad_images.size(), 1u) << r.summary();
  EXPECT_EQ(r.bad_images[0].first, 3);
  EXPECT_NE(r.bad_images[0].second.find("does not decode"), std::string::npos);
  r = checkMap(dir, true);
  EXPECT_TRUE(r.repaired);
  EXPECT_EQ(r.edges_bridged, 1u);
  EXPECT_EQ(r.quarantined, (std::vector<std::string>{"quarantine/000003.png"}));
  EXPECT_TRUE(fs::exists(dir / "quarantine" / "000003.png"));
  std::ifstream report(dir / "quarantine" / "report.txt");
  const std::string text((std::istreambuf_iterator<char>(report)), {});
  EXPECT_NE(text.find("node 3 removed: does not decode"), std::string::npos) << text;
  r = checkMap(dir, false);
  EXPECT_TRUE(r.clean()) << r.summary();
  EXPECT_EQ(r.components, 1u);
  const TopoMap map = MapStore::open(dir).load();
  EXPECT_EQ(map.nodeCount(), 5u);
  const auto path = Planner(map).plan(0, 5);
  ASSERT_TRUE(path.has_value());
  EXPECT_EQ(path->nodes, (std::vector<NodeId>{0, 1, 2, 4, 5}));
}

// Issue 20, findings 3 and 4: a damaged database. Check names it; --repair rebuilds it from the
// rows it can read and keeps the damaged file in quarantine/.
TEST(MapChecker, RebuildsADamagedDatabaseFromWhatItCanRead) {
  const auto src = makeTopomap("check_salvage", 8);
  const auto dir = src.parent_path() / "map";
  importTopomap(src, dir, {});
  int page = 0;
  {
    MapStore store = MapStore::open(dir, MapStore::Access::kWrite);
    store.saveEmbeddings("m", {{0, {1, 2}}, {1, {3, 4}}});
    SqliteStatement q(store.database(), "SELECT rootpage FROM sqlite_master WHERE name = ?");
    q.bind(1, std::string("embeddings"));
    ASSERT_TRUE(q.step());
    page = static_cast<int>(q.int64(0));
  }
  {
    std::fstream f(dir / "graph.sqlite", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(page - 1) * 4096);
    const std::string junk(64, '\x5a');
    f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  MapCheckReport r = checkMap(dir, false);
  EXPECT_FALSE(r.clean());
  EXPECT_THROW(MapStore::open(dir), InputError);
  r = checkMap(dir, true);
  ASSERT_TRUE(r.readable) << r.problem;
  EXPECT_TRUE(r.clean()) << r.summary();
  EXPECT_NE(r.salvage.find("nodes 8"), std::string::npos) << r.salvage;
  const TopoMap map = MapStore::open(dir).load();
  EXPECT_EQ(map.nodeCount(), 8u);
  EXPECT_EQ(map.edgeCount(), 7u);
  bool kept = false;
  for (const auto& f : fs::directory_iterator(dir / "quarantine"))
    kept |= f.path().filename().string().rfind("graph.sqlite.", 0) == 0;
  EXPECT_TRUE(kept);
}

// Issue 20, finding 3: check and --repair called a killed-before-first-node folder "not a gnm
// map". Check names it; --repair clears it; record could reuse it (MapStore test).
TEST(MapChecker, ClearsAnUnfinishedMap) {
  const auto dir = tempDir("check_unfinished") / "map";
  fs::create_directories(dir / "images");
  std::ofstream(dir / "graph.sqlite.new") << "half";
  MapCheckReport r = checkMap(dir, false);
  EXPECT_TRUE(r.unfinished);
  EXPECT_FALSE(r.clean());
  r = checkMap(dir, true);
  EXPECT_TRUE(r.repaired);
  EXPECT_FALSE(fs::exists(dir / "graph.sqlite.new"));
  EXPECT_NO_THROW(MapStore::create(dir, "r"));
}

TEST(MapRenderer, DrawsNodesEdgesAndThumbnails) {
  const auto src = makeTopomap("render", 5);
  const auto dir = src.parent_path() / "map";
  importTopomap(src, dir, {});
  MapStore store = MapStore::open(dir);
  TopoMap map = store.load();
  map.setOdometry(0, Pose2(0, 0, 0));
  NodeImages images(dir);
  const cv::Mat picture = renderMap(map, images, MapRenderOptions{800, 40, 10});
  EXPECT_EQ(picture.cols, 800);
  EXPECT_GT(picture.rows, 100);
  EXPECT_EQ(picture.type(), CV_8UC3);
  cv::Mat grey;
  cv::Mat diff = picture != cv::Scalar(250, 250, 250);
  EXPECT_GT(cv::countNonZero(diff.reshape(1)), 1000);
}

class EditorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto src = makeTopomap(
        std::string("editor_") + ::testing::UnitTest::GetInstance()->current_test_info()->name(),
        8);
    dir_ = src.parent_path() / "map";
    importTopomap(src, dir_, {});
    store_ = std::make_unique<MapStore>(MapStore::open(dir_, MapStore::Access::kWrite));
  }
  MapEditor editor(MapEditor::Hooks hooks = {}) {
    return MapEditor(*store_, out_, std::move(hooks));
  }
  fs::path dir_;
  std::unique_ptr<MapStore> store_;
  std::ostringstream out_;
};

TEST_F(EditorTest, EditsUndoAndSave) {
  MapEditor ed = editor();
  ed.executeScript("name 3 door; tag door narrow; add edge 7 0 9.5; delete edge 1 2");
  EXPECT_TRUE(ed.dirty());
  EXPECT_EQ(ed.map().node(3).name, "door");
  EXPECT_TRUE(ed.map().hasEdge(7, 0));
  EXPECT_FALSE(ed.map().hasEdge(1, 2));
  ed.execute("undo");
  EXPECT_TRUE(ed.map().hasEdge(1, 2));
  EXPECT_THROW(ed.execute("quit"), InputError);  // unsaved
  ed.execute("delete node 5");
  ed.execute("save");
  EXPECT_FALSE(ed.dirty());
  EXPECT_FALSE(ed.execute("quit"));
  const TopoMap saved = MapStore::open(dir_).load();
  EXPECT_EQ(saved.node(3).name, "door");
  EXPECT_TRUE(saved.node(3).hasTag("narrow"));
  EXPECT_EQ(saved.edge(7, 0).kind, EdgeKind::kManual);
  EXPECT_FALSE(saved.hasNode(5));
  EXPECT_FALSE(fs::exists(dir_ / "images" / "000005.png"));
}

TEST_F(EditorTest, PlansAndListsAndShows) {
  cv::Mat shown;
  MapEditor::Hooks hooks;
  hooks.show_image = [&](const cv::Mat& m, std::ostream&) { shown = m; };
  MapEditor ed = editor(hooks);
  ed.executeScript("name 6 kitchen; plan 0 kitchen; list named; show kitchen");
  EXPECT_NE(out_.str().find("path 0 -> 6: 7 nodes, cost 24.00"), std::string::npos) << out_.str();
  EXPECT_NE(out_.str().find("name kitchen"), std::string::npos);
  EXPECT_EQ(shown.cols, 16);
  ed.execute("plan 6 0");
  EXPECT_NE(out_.str().find("no path from node 6 back to node 0: the map has only traversal"),
            std::string::npos)
      << out_.str();
  EXPECT_NE(out_.str().find("record the return with `gnm map record --append`"), std::string::npos);
  const auto png = dir_.parent_path() / "node.png";
  ed.execute("show 2 --png " + png.string());
  EXPECT_FALSE(cv::imread(png.string()).empty());
}

TEST_F(EditorTest, BadCommandsThrowAndChangeNothing) {
  MapEditor ed = editor();
  EXPECT_THROW(ed.execute("frobnicate"), InputError);
  EXPECT_THROW(ed.execute("name 99 x"), InputError);
  EXPECT_THROW(ed.execute("add edge 0 1 far"), InputError);
  EXPECT_THROW(ed.execute("add edge 0 1 3"), InputError);  // exists
  EXPECT_THROW(ed.execute("undo"), InputError);
  EXPECT_THROW(ed.execute("prune"), InputError);  // no model given
  EXPECT_FALSE(ed.dirty());
  try {
    ed.execute("prune");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--model"), std::string::npos);
  }
}

TEST_F(EditorTest, ReadOnlyMapsRefuseEdits) {
  store_->setLocked(true);
  MapEditor ed = editor();
  EXPECT_NO_THROW(ed.executeScript("list; plan 0 3; info"));
  try {
    ed.execute("name 3 door");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("read-only"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ed.execute("delete node 1"), InputError);
  EXPECT_THROW(ed.execute("save"), InputError);
  EXPECT_FALSE(ed.dirty());
  ed.execute("unlock");
  EXPECT_NO_THROW(ed.execute("name 3 door"));
}

TEST_F(EditorTest, PrunesAndLinksWithAModel) {
  FakeDistanceModel model;
  MapEditor::Hooks hooks;
  hooks.model = [&]() -> DistanceModel& { return model; };
  MapEditor ed = editor(hooks);
  // The imported chain's images are places 0..7 one step apart: prune at 3 keeps 0, 3, 6, 7.
  ed.execute("prune 3");
  EXPECT_EQ(ed.map().nodeCount(), 4u);
  ed.execute("undo");
  EXPECT_EQ(ed.map().nodeCount(), 8u);
  // Within one traversal only revisits (10 s or more apart) are candidates: this chain was
  // imported at 1 s spacing, so nothing links; imported at 4 s, 0 -> 4 (4 steps) does.
  ed.execute("link 4.5");
  EXPECT_EQ(ed.map().edgeCount(), 7u);
  const auto src = makeTopomap("editor_link_dt4", 8);
  TopomapImportOptions slow;
  slow.dt = 4.0;
  importTopomap(src, src.parent_path() / "map", slow);
  MapStore store = MapStore::open(src.parent_path() / "map", MapStore::Access::kWrite);
  MapEditor ed4(store, out_, hooks);
  ed4.execute("link 4.5");
  ASSERT_TRUE(ed4.map().hasEdge(0, 4));
  EXPECT_EQ(ed4.map().edge(0, 4).kind, EdgeKind::kLinked);
  EXPECT_FALSE(ed4.map().hasEdge(0, 2));  // 8 s apart: the chain's business
}

TEST_F(EditorTest, CompletesCommandsNamesAndWords) {
  MapEditor ed = editor();
  ed.execute("name 4 hallway");
  EXPECT_EQ(ed.complete("un"), (std::vector<std::string>{"undo", "unlock", "untag"}));
  EXPECT_EQ(ed.complete("delete "), (std::vector<std::string>{"edge", "node"}));
  EXPECT_EQ(ed.complete("plan 0 ha"), (std::vector<std::string>{"hallway"}));
  EXPECT_EQ(ed.complete("show 7"), (std::vector<std::string>{"7"}));
}

TEST(MapEditorParsing, TokenizesQuotesAndSplitsScripts) {
  EXPECT_EQ(MapEditor::tokenize("show 'a b' c"), (std::vector<std::string>{"show", "a b", "c"}));
  EXPECT_EQ(MapEditor::splitScript("a; b 'x;y'\nc").size(), 3u);
  EXPECT_THROW(MapEditor::tokenize("show 'oops"), InputError);
}

}  // namespace
}  // namespace gnm::test
