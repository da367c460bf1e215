// Runs the real `gnm map ...` and `gnm plan` on maps imported from an authors'-style topomap.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "mapping/sqlite_db.h"
#include "tests/support/run_gnm.h"

namespace gnm::test {
namespace {
namespace fs = std::filesystem;

// A map of `n` nodes imported from a folder of numbered PNGs; returns the map directory.
fs::path importedMap(const std::string& name, int n = 8) {
  const auto dir = tempDir(name);
  fs::create_directories(dir / "topomap");
  for (int i = 0; i < n; ++i)
    cv::imwrite((dir / "topomap" / (std::to_string(i) + ".png")).string(),
                cv::Mat(24, 32, CV_8UC3, cv::Scalar(10 * i, 128, 255 - 10 * i)));
  const RunResult r = runGnm(
      {"map", "import", "--topomap", (dir / "topomap").string(), "--out", (dir / "map").string()});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return dir / "map";
}

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

bool has(const std::string& s, const std::string& what) {
  return s.find(what) != std::string::npos;
}

TEST(MapCli, ImportInfoPlanEditCheckShowExport) {
  const auto map = importedMap("map_cli_flow").string();
  RunResult r = runGnm({"map", "info", map, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "\"nodes\":8")) << r.out;
  EXPECT_TRUE(has(r.out, "\"temporal\":7")) << r.out;

  r = runGnm({"plan", map, "--from", "0", "--to", "5"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "path 0 -> 5: 6 nodes")) << r.out;

  r = runGnm({"plan", map, "--from", "5", "--to", "0"});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(has(r.out,
                  "no path from node 5 back to node 0: the map has only traversal 0 "
                  "(outbound, node 0 to node 7)"))
      << r.out;
  EXPECT_TRUE(has(r.out, "record the return with `gnm map record --append`")) << r.out;

  r = runGnm({"map", "edit", map, "-c", "name 7 dock; tag 0 start; add edge dock 0 2.5; save"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = runGnm({"plan", map, "--from", "dock", "--to", "2", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "\"kind\":\"manual\"")) << r.out;
  EXPECT_TRUE(has(r.out, "\"cost\":10.5")) << r.out;

  r = runGnm({"map", "check", map});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "ok")) << r.out;

  const auto png = fs::path(map).parent_path() / "map.png";
  r = runGnm({"map", "show", map, "--out", png.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_FALSE(cv::imread(png.string()).empty());

  const auto out = fs::path(map).parent_path() / "exported";
  r = runGnm({"map", "export", map, "--topomap", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(fs::exists(out / "7.png"));
  const auto route = fs::path(map).parent_path() / "route";
  r = runGnm({"map", "export", map, "--topomap", route.string(), "--from", "dock", "--to", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(fs::exists(route / "2.png"));  // dock, 0, 1
  EXPECT_FALSE(fs::exists(route / "3.png"));
}

TEST(MapCli, EditReadsCommandsFromStdinAndWarnsAboutUnsavedChanges) {
  const auto map = importedMap("map_cli_stdin").string();
  RunResult r = runCommand("printf 'name 3 door\\nlist named\\n' | " + shellQuote(GNM_BINARY) +
                           " map edit " + shellQuote(map));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "name door")) << r.out;
  EXPECT_TRUE(has(r.out, "unsaved changes discarded")) << r.out;
  r = runGnm({"plan", map, "--from", "door", "--to", "4"});
  EXPECT_EQ(r.exit_code, 2) << r.out;  // the name was never saved
}

struct BadMapCase {
  const char* name;
  std::function<void(const fs::path& map)> damage;
  std::vector<std::string> args;  // "MAP" is replaced by the map directory
  const char* expected;
};

void PrintTo(const BadMapCase& c, std::ostream* os) { *os << c.name; }

class BadMap : public ::testing::TestWithParam<BadMapCase> {};

TEST_P(BadMap, ExitsTwoWithOneClearLine) {
  const BadMapCase& c = GetParam();
  const auto map = importedMap(std::string("map_cli_bad_") + c.name);
  if (c.damage) c.damage(map);
  std::vector<std::string> args;
  for (const auto& a : c.args) args.push_back(a == "MAP" ? map.string() : a);
  const RunResult r = runGnm(args);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r.out, c.expected)) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadMap,
    ::testing::Values(
        BadMapCase{"corrupt_database",
                   [](const fs::path& m) {
                     std::ofstream(m / "graph.sqlite", std::ios::trunc) << std::string(8192, 'x');
                   },
                   {"map", "info", "MAP"},
                   "the map database is damaged"},
        BadMapCase{"missing_image",
                   [](const fs::path& m) { fs::remove(m / "images" / "000003.png"); },
                   {"plan", "MAP", "--from", "0", "--to", "5"},
                   "000003.png (node 3)"},
        BadMapCase{"newer_format",
                   [](const fs::path& m) {
                     SqliteDb db(m / "graph.sqlite", SqliteDb::Access::kReadWrite);
                     db.exec("UPDATE metadata SET value = '3' WHERE key = 'format_version'");
                   },
                   {"map", "info", "MAP"},
                   "newer than this gnm reads"},
        BadMapCase{
            "unknown_node", nullptr, {"plan", "MAP", "--from", "0", "--to", "99"}, "no node 99"},
        BadMapCase{"unknown_name",
                   nullptr,
                   {"plan", "MAP", "--from", "attic", "--to", "1"},
                   "no node named 'attic'"},
        BadMapCase{"edit_unknown_node",
                   nullptr,
                   {"map", "edit", "MAP", "-c", "delete node 42"},
                   "no node 42"},
        BadMapCase{"edit_locked",
                   [](const fs::path& m) {
                     const RunResult r = runGnm({"map", "edit", m.string(), "-c", "lock"});
                     EXPECT_EQ(r.exit_code, 0) << r.out;
                   },
                   {"map", "edit", "MAP", "-c", "name 2 door; save"},
                   "the map is read-only (locked"},
        BadMapCase{"not_a_map",
                   [](const fs::path& m) { fs::remove_all(m); },
                   {"map", "info", "MAP"},
                   "no such map directory"},
        BadMapCase{"check_corrupt",
                   [](const fs::path& m) {
                     std::ofstream(m / "graph.sqlite", std::ios::trunc) << std::string(8192, 'y');
                   },
                   {"map", "check", "MAP"},
                   "corrupt"}),
    [](const auto& info) { return std::string(info.param.name); });

// A map recorded by the format-1 gnm: read as it is, upgraded (one line said) by the first
// command that opens it for writing; then an edge's pose shows in `plan --json` and the editor.
TEST(MapCli, AFormat1MapIsUpgradedByAWriterAndEdgePosesShow) {
  const auto map = tempDir("map_cli_format1") / "map";
  fs::copy(sourcePath("tests/data/map_format1"), map, fs::copy_options::recursive);
  RunResult r = runGnm({"map", "info", map.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "format      1 ")) << r.out;
  EXPECT_FALSE(has(r.out, "upgraded")) << r.out;
  r = runGnm({"map", "edit", map.string(), "-c", "info"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, (map / "graph.sqlite").string() + ": upgraded the map from format 1 -> 2"))
      << r.out;
  r = runGnm({"map", "edit", map.string(), "-c", "info"});
  EXPECT_FALSE(has(r.out, "upgraded")) << r.out;
  r = runGnm({"map", "info", map.string(), "--json"});
  EXPECT_TRUE(has(r.out, "\"format_version\":2")) << r.out;

  {
    SqliteDb db(map / "graph.sqlite", SqliteDb::Access::kReadWrite);
    db.exec(
        "UPDATE edges SET pose_x = 0.25, pose_y = 0.5, pose_yaw = -0.75, pose_sd_xy = 0.2, "
        "pose_sd_yaw = 0.1 WHERE source = 1 AND target = 2");
  }
  r = runGnm({"plan", map.string(), "--from", "dock", "--to", "3", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out,
                  "\"kind\":\"manual\",\"model\":\"\",\"pose\":{\"x\":0.25,\"y\":0.5,"
                  "\"yaw\":-0.75,\"sd_xy\":0.2,\"sd_yaw\":0.1}}"))
      << r.out;
  EXPECT_EQ(r.out.find("\"pose\""), r.out.rfind("\"pose\"")) << r.out;  // the other edges: none
  r = runGnm({"map", "edit", map.string(), "-c", "list edges"});
  EXPECT_TRUE(has(r.out, "1 -> 2  4.50  manual  pose 0.25,0.50,-0.75 sd 0.20,0.10")) << r.out;
}

TEST(MapCli, EditOnAMapWithoutWritePermissionIsRefused) {
  if (geteuid() == 0)
    GTEST_SKIP() << "root writes regardless of permissions; the lock case covers it";
  const auto map = importedMap("map_cli_readonly");
  fs::permissions(map / "graph.sqlite", fs::perms::owner_read, fs::perm_options::replace);
  fs::permissions(map, fs::perms::owner_read | fs::perms::owner_exec, fs::perm_options::replace);
  const RunResult info = runGnm({"map", "info", map.string()});
  const RunResult edit = runGnm({"map", "edit", map.string(), "-c", "name 2 door"});
  fs::permissions(map, fs::perms::owner_all, fs::perm_options::replace);
  fs::permissions(map / "graph.sqlite", fs::perms::owner_read | fs::perms::owner_write,
                  fs::perm_options::replace);
  EXPECT_EQ(info.exit_code, 0) << info.out;
  EXPECT_EQ(edit.exit_code, 2) << edit.out;
  EXPECT_TRUE(has(edit.out, "read-only")) << edit.out;
}

TEST(MapCli, CheckReportsThenRepairsDanglingRows) {
  const auto map = importedMap("map_cli_repair");
  fs::remove(map / "images" / "000004.png");
  std::ofstream(map / "images" / "000008.png.tmp") << "half";
  RunResult r = runGnm({"map", "check", map.string()});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(has(r.out, "node 4: images/000004.png: missing")) << r.out;
  EXPECT_TRUE(has(r.out, "000008.png.tmp: partial write")) << r.out;
  r = runGnm({"map", "check", map.string(), "--repair", "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "\"repaired\":true")) << r.out;
  r = runGnm({"map", "info", map.string(), "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "\"nodes\":7")) << r.out;
  EXPECT_TRUE(has(r.out, "\"components\":1")) << r.out;  // 3 -> 5 bridges where 4 was
}

TEST(MapCli, ImportRejectsAGappedFolder) {
  const auto dir = tempDir("map_cli_gap");
  fs::create_directories(dir / "topomap");
  for (int i : {0, 1, 3})
    cv::imwrite((dir / "topomap" / (std::to_string(i) + ".png")).string(), cv::Mat(8, 8, CV_8UC3));
  const RunResult r = runGnm(
      {"map", "import", "--topomap", (dir / "topomap").string(), "--out", (dir / "map").string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r.out, "2.png is missing")) << r.out;
  EXPECT_FALSE(fs::exists(dir / "map"));
}

TEST(MapCli, InteractiveShellCompletesWithTabAndKeepsHistory) {
  if (runCommand("command -v script").exit_code != 0) GTEST_SKIP() << "no `script` to give a pty";
  const auto map = importedMap("map_cli_interactive").string();
  const auto home = fs::path(map).parent_path() / "home";
  fs::create_directories(home);
  // A terminal session: Tab completes the name typed so far; quit refuses unsaved changes.
  const RunResult r = runCommand(
      "printf 'name 4 hall\\nplan 0 ha\\t\\nquit\\nsave\\nquit\\n' | HOME=" +
      shellQuote(home.string()) + " timeout 20 script -qec " +
      shellQuote(shellQuote(GNM_BINARY) + " map edit " + shellQuote(map)) + " /dev/null");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "node 4 named hall")) << r.out;
  EXPECT_TRUE(has(r.out, "path 0 -> 4: 5 nodes")) << r.out;
  EXPECT_TRUE(has(r.out, "error: unsaved changes")) << r.out;
  EXPECT_TRUE(has(r.out, "saved 8 nodes")) << r.out;
  EXPECT_TRUE(fs::exists(home / ".gnm_map_history"));
  EXPECT_EQ(runGnm({"plan", map, "--from", "hall", "--to", "5"}).exit_code, 0);
}

}  // namespace
}  // namespace gnm::test
