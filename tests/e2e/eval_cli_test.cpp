// `gnm eval` through the real binary: a toy suite runs both methods with the shipped model and
// writes the table, the JSON and a run log per episode (the score itself is not asserted); bad
// suites exit 2 naming file:line before anything runs.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <fstream>

#include "tests/support/run_gnm.h"

namespace gnm::test {
namespace {
namespace fs = std::filesystem;

bool has(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

const std::string kModel = std::string(GNM_SOURCE_DIR) + "/examples/models/gnm_sim.yaml";

std::string toySuite(const std::string& extra = "", const std::string& robots = "[locobot]",
                     const std::string& methods = "[gnm, authors]") {
  return "format: gnm-eval/1\n"
         "model: " + kModel + "\n"
         "methods: " + methods + "\n"
         "robots: " + robots + "\n"
         "worlds:\n"
         "  toy: {generate: {style: office, seed: 1001, size: [8, 7]}}\n"
         "routes: {count: 1, length: 3, seed: 2}\n"
         "success_radius: 1.0\n"
         "limits: {time_factor: 2, min_time: 20}\n" + extra;
}

fs::path writeSuite(const fs::path& dir, const std::string& text) {
  const fs::path p = dir / "suite.yaml";
  std::ofstream(p) << text;
  return p;
}

TEST(Eval, ToySuiteRunsBothMethodsAndWritesTheTableAndJson) {
  const auto dir = tempDir("eval_toy");
  const fs::path suite = writeSuite(dir, toySuite());
  const fs::path out = dir / "out";
  const RunResult r = runGnm({"eval", suite.string(), "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  // the table: robots as columns, methods x degradations as rows
  EXPECT_TRUE(has(r.out, "method")) << r.out;
  EXPECT_TRUE(has(r.out, "locobot")) << r.out;
  EXPECT_TRUE(has(r.out, "gnm       none")) << r.out;
  EXPECT_TRUE(has(r.out, "authors   none")) << r.out;
  EXPECT_TRUE(has(r.out, "[2/2] toy/locobot/r0/none/")) << r.out;

  const YAML::Node j = YAML::LoadFile((out / "results.json").string());  // JSON is YAML
  EXPECT_EQ(j["format"].as<std::string>(), "gnm-eval-results/1");
  ASSERT_EQ(j["episodes"].size(), 2u);
  ASSERT_EQ(j["cells"].size(), 2u);
  for (const auto& e : j["episodes"]) {
    ASSERT_TRUE(e["ran"].as<bool>()) << e["skipped"];
    for (const char* k : {"success", "reached", "outcome", "final_distance", "progress",
                          "collisions", "path_ratio", "time", "steps", "step_ms", "run_log"})
      EXPECT_TRUE(e[k]) << k;
    const double progress = e["progress"].as<double>();
    EXPECT_GE(progress, 0.0);
    EXPECT_LE(progress, 1.0);
    EXPECT_TRUE(fs::exists(fs::path(e["run_log"].as<std::string>()) / "steps.jsonl"));
  }
  EXPECT_EQ(j["episodes"][0]["method"].as<std::string>(), "gnm");
  EXPECT_EQ(j["episodes"][1]["method"].as<std::string>(), "authors");
  for (const auto& c : j["cells"])
    for (const char* k : {"method", "degradation", "robot", "episodes", "success", "progress",
                          "collisions", "path_ratio", "time"})
      EXPECT_TRUE(c[k]) << k;

  // --json prints the same document; a filter that matches nothing is bad input
  const RunResult none =
      runGnm({"eval", suite.string(), "--out", (dir / "out2").string(), "--episodes-filter", "nope"});
  EXPECT_EQ(none.exit_code, 2) << none.out;
}

std::string withTrainingSeed(std::string s) {
  s.replace(s.find("seed: 1001"), 10, "seed: 3");
  return s;
}

struct BadSuite {
  const char* name;
  std::string text;
  int line;
  const char* says;
};

TEST(Eval, BadSuitesExit2NamingFileAndLine) {
  const auto dir = tempDir("eval_bad");
  const std::vector<BadSuite> cases = {
      {"unknown key", toySuite("colour: blue\n"), 10, "colour: unknown key"},
      {"wrong type", toySuite("start_noise: {position: far}\n"), 10,
       "start_noise.position: expected a number"},
      {"missing world",
       "format: gnm-eval/1\nmodel: " + kModel +
           "\nmethods: [gnm]\nrobots: [locobot]\nworlds:\n  w: {file: /no/such/world.ot}\n",
       6, "no such file /no/such/world.ot"},
      {"unknown robot", toySuite("", "[locobot, r2d2]"), 4, "robots: expected a robot name"},
      {"unknown method", toySuite("", "[locobot]", "[gnm, magic]"), 3,
       "methods: expected gnm or authors, got 'magic'"},
      {"unknown degradation", toySuite("degradations:\n  bent: {wobble: 2}\n"), 11,
       "degradations.bent.wobble: unknown key"},
      {"training world", withTrainingSeed(toySuite()), 6, "worlds.toy.generate.seed: expected"},
  };
  for (const BadSuite& c : cases) {
    const fs::path suite = writeSuite(dir, c.text);
    const RunResult r = runGnm({"eval", suite.string(), "--out", (dir / "out").string()});
    EXPECT_EQ(r.exit_code, 2) << c.name << "\n" << r.out;
    if (c.line > 0)
      EXPECT_TRUE(has(r.out, suite.string() + ":" + std::to_string(c.line) + ":"))
          << c.name << "\n" << r.out;
    EXPECT_TRUE(has(r.out, c.says)) << c.name << "\n" << r.out;
    EXPECT_FALSE(fs::exists(dir / "out")) << c.name << ": it ran";
  }
}

}  // namespace
}  // namespace gnm::test
