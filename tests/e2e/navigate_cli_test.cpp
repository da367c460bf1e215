// Runs the real `gnm navigate goal`, `gnm run show|info` and `gnm mission check|run` in the
// simulator on a tiny world and a short recorded map, with the random-weight fixture model. They
// assert behaviour (exit codes, logs, errors), never that a random model gets anywhere.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "policy/run_log.h"
#include "tests/support/run_gnm.h"

namespace gnm::test {
namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;

bool has(const std::string& s, const std::string& what) {
  return s.find(what) != std::string::npos;
}

std::string model() { return std::string(GNM_MODEL_FIXTURES) + "/crop/model.yaml"; }

struct Scene {
  fs::path dir, world, route, map;
  std::string start;
};

// A small world, a 4 m route and a map recorded along it (node 5 named "door"), made once.
const Scene& scene() {
  static Scene s = [] {
    Scene out;
    // One scene per test process: ctest runs every test in its own process, in parallel.
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    out.dir = tempDir(std::string("navigate_scene_") + (info ? info->test_suite_name() : "") + "_" +
                      (info ? info->name() : "main"));
    out.world = out.dir / "w.ot";
    out.route = out.dir / "route.yaml";
    out.map = out.dir / "map";
    makeOfficeWorldAndRoute(out.world, out.route, "8x6", "4");
    RunResult r =
        runGnm({"map", "record", "--robot", "locobot", "--sim", out.world.string(), "--teleop",
                "path:" + out.route.string(), "--out", out.map.string(), "--dt", "1"});
    EXPECT_EQ(r.exit_code, 0) << r.out;
    r = runGnm({"map", "edit", out.map.string(), "-c", "name 5 door; save"});
    EXPECT_EQ(r.exit_code, 0) << r.out;
    return out;
  }();
  return s;
}

std::vector<std::string> navArgs(const fs::path& log, const std::string& time_limit) {
  return {"navigate", "goal",      "--map",        scene().map.string(),
          "--robot",  "locobot",   "--sim",        scene().world.string(),
          "--model",  model(),     "--time-limit", time_limit,
          "--log",    log.string()};
}

std::string readFile(const fs::path& p) {
  std::ifstream f(p);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

TEST(NavigateCli, HelpAndBadInput) {
  RunResult r = runGnm({"navigate", "goal", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_TRUE(has(r.out, "--time-limit")) << r.out;
  const auto dir = tempDir("navigate_bad");
  auto args = navArgs(dir / "log", "5");
  r = runGnm(args);  // no goal
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r.out, "give exactly one goal")) << r.out;
  args.insert(args.end(), {"--node", "999"});
  r = runGnm(args);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r.out, "999")) << r.out;
  EXPECT_FALSE(fs::exists(dir / "log"));  // nothing moved, nothing logged
  r = runGnm({"navigate", "goal", "--map", scene().map.string(), "--robot", "locobot", "--model",
              model(), "--name", "nowhere", "--sim", scene().world.string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r.out, "no node is named 'nowhere'")) << r.out;
  r = runGnm({"navigate", "goal", "--map", scene().map.string(), "--robot", "locobot", "--model",
              model(), "--node", "3", "--start", "1,2,0"});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r.out, "--start needs --sim")) << r.out;
  r = runGnm({"navigate", "goal", "--map", (dir / "nomap").string(), "--robot", "locobot",
              "--model", model(), "--node", "3"});
  EXPECT_EQ(r.exit_code, 2) << r.out;
}

TEST(NavigateCli, StopsOnTheTimeLimitAndExits1) {
  const auto dir = tempDir("navigate_time_limit");
  // 1 s of robot time is less than the 1.25 s the context needs at 4 Hz: it cannot get there.
  auto args = navArgs(dir / "log", "1");
  args.insert(args.end(), {"--node", "12"});
  const RunResult r = runGnm(args);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(has(r.out, "did not reach node 12: time_limit")) << r.out;
  const RunLogData d = RunLog::read(dir / "log");
  EXPECT_EQ(d.meta.outcome, "time_limit");
  EXPECT_EQ(d.events.back().kind, "time_limit");
}

TEST(NavigateCli, WritesALogWithJsonEventsAndDrawsIt) {
  const auto dir = tempDir("navigate_log");
  auto args = navArgs(dir / "log", "4");
  args.insert(args.end(), {"--name", "door", "--json", "--log-frames"});
  const RunResult r = runGnm(args);
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.out;
  const RunLogData d = RunLog::read(dir / "log");
  EXPECT_EQ(d.meta.goal_kind, "name");
  EXPECT_EQ(d.meta.goal_node, 5);
  EXPECT_EQ(r.exit_code == 0, d.meta.outcome == "reached") << d.meta.outcome;
  EXPECT_NE(d.meta.outcome, "running");
  ASSERT_FALSE(d.steps.empty());
  EXPECT_TRUE(d.steps.front().true_pose.has_value());  // the CLI's, for scoring and drawing
  EXPECT_FALSE(fs::is_empty(dir / "log" / "frames"));
  EXPECT_TRUE(has(r.out, "{\"event\":\"start\"")) << r.out;
  EXPECT_TRUE(has(r.out, "{\"event\":\"result\",\"outcome\":\"" + d.meta.outcome)) << r.out;

  RunResult show =
      runGnm({"run", "show", (dir / "log").string(), "--out", (dir / "run.png").string()});
  EXPECT_EQ(show.exit_code, 0) << show.out;
  EXPECT_TRUE(fs::exists(dir / "run.png"));
  EXPECT_TRUE(has(show.out, "over ")) << show.out;
  show = runGnm({"run", "info", (dir / "log").string(), "--json"});
  EXPECT_EQ(show.exit_code, 0) << show.out;
  EXPECT_TRUE(has(show.out, "\"steps\":" + std::to_string(d.steps.size()))) << show.out;
  // Why it did what it did: every step that acted logged each stage's decision.
  const RunLogStep& last = d.steps.back();
  EXPECT_FALSE(last.why.empty());
  bool localised = false;
  for (const auto& [stage, decision] : last.why) localised |= stage == "localise";
  EXPECT_TRUE(localised);
  show = runGnm({"run", "info", (dir / "log").string(), "--at", std::to_string(last.t)});
  EXPECT_EQ(show.exit_code, 0) << show.out;
  EXPECT_TRUE(has(show.out, "localise")) << show.out;
  EXPECT_TRUE(has(show.out, last.why.front().second.substr(0, 20))) << show.out;
  show = runGnm({"run", "show", dir.string(), "--out", (dir / "x.png").string()});
  EXPECT_EQ(show.exit_code, 2) << show.out;
  EXPECT_TRUE(has(show.out, "not a run log")) << show.out;
}

TEST(PlanCli, ToImageSaysWhichNodeAPhotoShowsWithoutDriving) {
  const auto dir = tempDir("plan_to_image");
  fs::copy_file(scene().map / "images" / "000012.png", dir / "goal.png");
  const std::string map = scene().map.string(), goal = (dir / "goal.png").string();
  RunResult r = runGnm({"plan", map, "--to-image", goal, "--model", model()});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "node 12")) << r.out;
  r = runGnm({"plan", map, "--to-image", goal, "--model", model(), "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "\"verdict\"")) << r.out;
  EXPECT_TRUE(has(r.out, "\"node\":12")) << r.out;
  EXPECT_EQ(runGnm({"plan", map, "--to-image", (dir / "none.png").string(), "--model", model()})
                .exit_code,
            2);
  EXPECT_EQ(runGnm({"plan", map, "--to", "3", "--to-image", goal}).exit_code, 2);
  EXPECT_EQ(runGnm({"plan", map, "--to", "3"}).exit_code, 2);  // no --from
}

TEST(NavigateCli, ImageGoalIsLocalisedInTheMap) {
  const auto dir = tempDir("navigate_image");
  fs::copy_file(scene().map / "images" / "000012.png", dir / "goal.png");
  auto args = navArgs(dir / "log", "3");
  args.insert(args.end(), {"--image", (dir / "goal.png").string()});
  const RunResult r = runGnm(args);
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.out;
  const RunLogData d = RunLog::read(dir / "log");
  EXPECT_EQ(d.meta.goal_kind, "image");
  EXPECT_GE(d.meta.goal_node, 0);
  args = navArgs(dir / "log2", "3");
  args.insert(args.end(), {"--image", (dir / "missing.png").string()});
  EXPECT_EQ(runGnm(args).exit_code, 2);
}

TEST(NavigateCli, CtrlCStopsWritesTheLogAndExits) {
  const auto dir = tempDir("navigate_sigint");
  auto args = navArgs(dir / "log", "0");  // no time limit: only Ctrl-C ends it
  args.insert(args.end(), {"--node", "15", "--realtime", "--allow-collisions"});
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open((dir / "out.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> argv{const_cast<char*>(GNM_BINARY)};
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(GNM_BINARY, argv.data());
    _exit(127);
  }
  const auto until = std::chrono::steady_clock::now() + 60s;
  const fs::path steps = dir / "log" / "steps.jsonl";
  while (std::chrono::steady_clock::now() < until &&
         !(fs::exists(steps) && fs::file_size(steps) > 0))
    std::this_thread::sleep_for(50ms);
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << readFile(dir / "out.txt");
  EXPECT_EQ(WEXITSTATUS(status), 1) << readFile(dir / "out.txt");
  const RunLogData d = RunLog::read(dir / "log");
  EXPECT_EQ(d.meta.outcome, "interrupted");
  EXPECT_FALSE(d.steps.empty());
}

std::string missionText(const std::string& steps) {
  return "robot: locobot\nmap: " + scene().map.string() + "\nmodel: " + model() +
         "\nsim:\n  world: " + scene().world.string() +
         "\ndefaults:\n  time_limit: 1\n  on_failure: skip\nsteps:\n" + steps;
}

TEST(MissionCli, BadMissionFilesNameFileAndLine) {
  const auto dir = tempDir("mission_bad");
  struct Case {
    std::string steps, expect;
  };
  const std::vector<Case> cases = {
      {"  - go: {node: 999}\n", "m.yaml:10: steps[0].go.node: no node 999"},
      {"  - wait: 1\n  - go: {name: kitchen}\n", "m.yaml:11: steps[1].go.name:"},
      {"  - go: {node: 3}\n    on_failure: retry\n", "m.yaml:11: steps[0].on_failure: expected"},
      {"  - go: {node: 3}\n    time_limit: -2\n", "m.yaml:11: steps[0].time_limit: expected"},
      {"  - wiat: 3\n", "m.yaml:10: steps[0].wiat: unknown step"},
      {"  - repeat: 0\n    steps: [{wait: 1}]\n", "m.yaml:10: steps[0].repeat: expected"},
      {"  - go: {image: nope.png}\n", "m.yaml:10: steps[0].go.image: expected an image"},
      // Finite, physical seconds (issue 20: `wait: .inf` and `time_limit: 1e-320` were taken).
      {"  - wait: .inf\n", "m.yaml:10: steps[0].wait: expected seconds in [0.01, 1e6)"},
      {"  - go: {node: 3}\n    time_limit: 1e-320\n",
       "m.yaml:11: steps[0].time_limit: expected seconds in [0.01, 1e6)"},
  };
  for (const auto& c : cases) {
    writeFile(dir / "m.yaml", missionText(c.steps));
    const RunResult r =
        runGnm({"mission", "run", (dir / "m.yaml").string(), "--log", (dir / "log").string()});
    EXPECT_EQ(r.exit_code, 2) << c.steps << r.out;
    EXPECT_TRUE(has(r.out, c.expect)) << c.steps << r.out;
    EXPECT_FALSE(fs::exists(dir / "log")) << "the robot moved before validation: " << c.steps;
  }
  writeFile(dir / "m.yaml", "robot: locobot\nmap: nowhere\nmodel: x.yaml\nsteps: [{wait: 1}]\n");
  const RunResult r = runGnm({"mission", "check", (dir / "m.yaml").string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r.out, "m.yaml:2: map: expected a map directory")) << r.out;
  // A path the system cannot even look up (a component over NAME_MAX) is missing, not a crash.
  writeFile(dir / "m.yaml", "robot: " + std::string(300, 'r') +
                                ".yaml\nmap: nowhere\nmodel: x.yaml\nsteps: [{wait: 1}]\n");
  const RunResult long_name = runGnm({"mission", "check", (dir / "m.yaml").string()});
  EXPECT_EQ(long_name.exit_code, 2) << long_name.out;
  EXPECT_TRUE(has(long_name.out, "m.yaml:1: robot: expected a robot name or file"))
      << long_name.out;
}

TEST(MissionCli, RunsStepsWithSkipRetryAndAbort) {
  const auto dir = tempDir("mission_run");
  writeFile(dir / "m.yaml", missionText("  - wait: 0.5\n"
                                        "  - go: {node: 2}\n"  // 1 s: cannot get there
                                        "  - repeat: 2\n"
                                        "    steps:\n"
                                        "      - go: {name: door}\n"
                                        "        on_failure: retry 1\n"
                                        "  - wait: 1\n"));
  RunResult r = runGnm({"mission", "check", (dir / "m.yaml").string()});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "3 go steps")) << r.out;
  r = runGnm({"mission", "run", (dir / "m.yaml").string(), "--log", (dir / "log").string()});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(has(r.out, "steps[0] wait 0.5 s: ok")) << r.out;
  EXPECT_TRUE(has(r.out, "steps[1] go node 2: FAILED, skipped")) << r.out;
  // retry 1: two attempts, then the mission aborts before the last wait
  EXPECT_TRUE(has(r.out, "steps[2].steps[0]#1 go name door: FAILED (time_limit, 2 attempts"))
      << r.out;
  EXPECT_FALSE(has(r.out, "steps[3]")) << r.out;
  EXPECT_TRUE(fs::exists(dir / "log" / "mission.yaml"));
  EXPECT_TRUE(fs::exists(dir / "log" / "01-go-attempt-1" / "run.yaml"));
  EXPECT_TRUE(fs::exists(dir / "log" / "02-go-attempt-2" / "run.yaml"));
}

}  // namespace
}  // namespace gnm::test
