// Runs the real `gnm map prune` and `gnm map link` with a GNM bundle: a random network exported
// by the project's scripts (what it predicts is noise, so these tests check the plumbing and the
// invariants, not the quality of the links).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "tests/e2e/map_test_bundle.h"
#include "tests/support/run_gnm.h"

namespace gnm::test {
namespace {
namespace fs = std::filesystem;

bool has(const std::string& s, const std::string& what) {
  return s.find(what) != std::string::npos;
}
int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

fs::path texturedMap(const std::string& name, int n) {
  const auto dir = tempDir(name);
  fs::create_directories(dir / "topomap");
  for (int i = 0; i < n; ++i) {
    cv::Mat img(96, 128, CV_8UC3);
    cv::randu(img, cv::Scalar::all(0), cv::Scalar::all(255));
    img.rowRange(0, 40).setTo(cv::Scalar(20 * i, 80, 200 - 10 * i));
    cv::imwrite((dir / "topomap" / (std::to_string(i) + ".png")).string(), img);
  }
  const RunResult r = runGnm(
      {"map", "import", "--topomap", (dir / "topomap").string(), "--out", (dir / "map").string()});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return dir / "map";
}

TEST(MapModel, PruneKeepsNamedNodesAndEndsThenLinkAddsScoredEdges) {
  const std::string model = randomGnmBundle();
  const auto map = texturedMap("map_model_prune_link", 12).string();
  ASSERT_EQ(runGnm({"map", "edit", map, "-c", "name 5 door; save"}).exit_code, 0);
  // A threshold above anything the network predicts: every unnamed interior node is redundant.
  RunResult r = runGnm({"map", "prune", map, "--model", model, "--threshold", "1e9", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "\"kept_named\":[5]")) << r.out;
  EXPECT_TRUE(has(r.out, "\"nodes_after\":3")) << r.out;  // 0, door, 11
  EXPECT_TRUE(has(r.out, "\"saved\":true")) << r.out;
  r = runGnm({"plan", map, "--from", "0", "--to", "11", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "\"name\":\"door\"")) << r.out;  // the route still passes the door
  EXPECT_TRUE(has(r.out, "\"model\":\"gnm_random\"")) << r.out;

  const auto map2 = texturedMap("map_model_link", 12).string();
  r = runGnm({"map", "link", map2, "--model", model, "--threshold", "1e9", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "\"saved\":true")) << r.out;
  EXPECT_FALSE(has(r.out, "\"added\":0,")) << r.out;
  r = runGnm({"map", "info", map2, "--json"});
  EXPECT_TRUE(has(r.out, "\"model\":\"gnm_random\"")) << r.out;
  EXPECT_FALSE(has(r.out, "\"linked\":0")) << r.out;
  EXPECT_EQ(runGnm({"map", "check", map2}).exit_code, 0);
  // The shell's link uses the same model; a dry run changes nothing.
  r = runGnm({"map", "link", map2, "--model", model, "--dry-run"});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "would link 0 edges")) << r.out;
  r = runGnm({"map", "edit", map2, "--model", model, "-c", "prune 1e9; save; info"});
  EXPECT_EQ(r.exit_code, 0) << r.out;
}

TEST(MapModel, BadModelOrLockedMapExitTwoWithOneLine) {
  const auto map = texturedMap("map_model_bad", 6).string();
  RunResult r = runGnm({"map", "prune", map, "--model", "/nonexistent/gnm.yaml"});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  ASSERT_EQ(runGnm({"map", "edit", map, "-c", "lock"}).exit_code, 0);
  r = runGnm({"map", "link", map, "--model", "/nonexistent/gnm.yaml"});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r.out, "read-only (locked")) << r.out;  // refused before the model loads
  EXPECT_EQ(lines(r.out), 1) << r.out;
  r = runGnm({"map", "edit", map, "-c", "prune"});
  EXPECT_EQ(r.exit_code, 2) << r.out;
}

}  // namespace
}  // namespace gnm::test
