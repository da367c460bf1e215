// Runs the real `gnm demo` end to end with the random-weight fixture model on a short route: it
// must produce every file and an honest exit code, not succeed (the model is random).
#include <gtest/gtest.h>

#include "policy/run_log.h"
#include "tests/support/run_gnm.h"

namespace gnm::test {
namespace {
namespace fs = std::filesystem;

bool has(const std::string& s, const std::string& what) {
  return s.find(what) != std::string::npos;
}

TEST(Demo, RunsTheWholeLoopAndWritesEverything) {
  const auto dir = tempDir("demo_run");
  const std::string model = std::string(GNM_MODEL_FIXTURES) + "/crop/model.yaml";
  const RunResult r = runGnm({"demo", "--out", (dir / "out").string(), "--model", model, "--length",
                              "4", "--time-limit", "8"});
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.out;
  for (const char* f : {"world.ot", "route.yaml", "map/graph.sqlite", "goal.png", "run/run.yaml",
                        "run/steps.jsonl", "run.png", "demo.log"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f << "\n" << r.out;
  const RunLogData d = RunLog::read(dir / "out" / "run");
  EXPECT_EQ(d.meta.goal_kind, "image");
  EXPECT_NE(d.meta.outcome, "running");
  EXPECT_TRUE(has(r.out, r.exit_code == 0 ? "demo: SUCCESS" : "demo: FAILED")) << r.out;
  // the folder is not empty now: refused, nothing overwritten
  const RunResult again = runGnm({"demo", "--out", (dir / "out").string(), "--model", model});
  EXPECT_EQ(again.exit_code, 2) << again.out;
}

// The patrol demo with the shipped model (the random fixture's pruning drops node 0, which the
// patrol's last step goes to) and 4 robot seconds a go step: it must build the map, print every
// step and draw the picture; whether the patrol completes is the benchmark's business.
TEST(Demo, MissionBuildsThePatrolRunsItAndDrawsEveryGoStep) {
  const auto dir = tempDir("demo_mission");
  const fs::path out = dir / "out";
  const RunResult r = runGnm({"demo", "--mission", "--out", out.string(), "--time-limit", "4"});
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.out;
  for (const char* f : {"world.ot", "map/graph.sqlite", "office_goal.png", "office_patrol.yaml",
                        "runs/01-go-attempt-1/steps.jsonl", "patrol.png", "demo.log"})
    EXPECT_TRUE(fs::exists(out / f)) << f << "\n" << r.out;
  EXPECT_TRUE(has(r.out, "01-go-attempt-1: node 15 'door'")) << r.out;
  EXPECT_TRUE(has(r.out, "steps[0] go name door: ")) << r.out;
  EXPECT_TRUE(has(r.out, r.exit_code == 0 ? "the patrol COMPLETED" : "the patrol NOT COMPLETED"))
      << r.out;
  const RunLogData d = RunLog::read(out / "runs" / "01-go-attempt-1");
  EXPECT_EQ(d.meta.goal_value, "door");
  EXPECT_TRUE(d.steps.front().true_pose.has_value());
  const RunResult again = runGnm({"demo", "--mission", "--out", out.string()});
  EXPECT_EQ(again.exit_code, 2) << again.out;
  EXPECT_EQ(runGnm({"demo", "--mission", "--length", "4"}).exit_code, 2);
}

TEST(Demo, MissingModelIsOneClearLine) {
  const auto dir = tempDir("demo_no_model");
  const RunResult r =
      runGnm({"demo", "--out", (dir / "out").string(), "--model", (dir / "none.yaml").string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r.out, "none.yaml: no model there")) << r.out;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace
}  // namespace gnm::test
