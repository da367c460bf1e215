// gnm mission check: where a simulated mission starts, and steps the map can never plan.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/support/run_gnm.h"

namespace gnm::test {
namespace {
namespace fs = std::filesystem;

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// One forward traversal of the shipped office route, recorded in the simulator.
fs::path recordOneWay(const fs::path& dir) {
  const std::string src = GNM_SOURCE_DIR;
  const RunResult r =
      runGnm({"map", "record", "--robot", "locobot", "--sim", src + "/examples/worlds/office.ot",
              "--teleop", "path:" + src + "/examples/worlds/office_route.yaml", "--out",
              (dir / "map").string(), "--dt", "1"});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return dir / "map";
}

fs::path writeMission(const fs::path& dir, const std::string& sim_extra, const std::string& steps) {
  const std::string src = GNM_SOURCE_DIR;
  const fs::path f = dir / "m.yaml";
  std::ofstream(f) << "robot: locobot\nmap: map\nmodel: " << src
                   << "/examples/models/gnm_sim.yaml\nsim:\n  world: " << src
                   << "/examples/worlds/office.ot\n"
                   << sim_extra << "steps:\n"
                   << steps;
  return f;
}

TEST(MissionStart, TheRobotStartsAtTheTeachStartAndAMissingReturnIsReported) {
  const fs::path dir = tempDir("mission_start");
  recordOneWay(dir);
  // The route starts at (2.525, 5.275); the noise is 0.1 m per axis.
  fs::path m = writeMission(dir, "", "  - go: {node: 5}\n");
  RunResult r = runGnm({"mission", "check", m.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "near node 0 (the teach start)")) << r.out;

  m = writeMission(dir, "", "  - go: {node: 5}\n  - wait: 1\n  - go: {node: 0}\n");
  r = runGnm({"mission", "check", m.string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r.out,
                  "m.yaml:9: steps[2].go.node: no path from node 5 back to node 0: the "
                  "map has only traversal 0 (outbound"))
      << r.out;
  EXPECT_TRUE(has(r.out, "record the return with `gnm map record --append`")) << r.out;
  EXPECT_TRUE(has(r.out, "(node 5 is the goal of steps[0])")) << r.out;

  m = writeMission(dir, "", "  - go: {name: kitchen}\n");
  r = runGnm({"mission", "check", m.string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r.out, "m.yaml:7: steps[0].go.name: ")) << r.out;
  EXPECT_TRUE(has(r.out, "no node is named 'kitchen'")) << r.out;
}

TEST(MissionStart, AStartOutsideTheWorldOrInAnObstacleNamesItsLine) {
  const fs::path dir = tempDir("mission_bad_start");
  recordOneWay(dir);
  fs::path m = writeMission(dir, "  start: [50, 50, 0]\n", "  - go: {node: 5}\n");
  RunResult r = runGnm({"mission", "check", m.string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r.out, "m.yaml:6: sim.start: start pose (50, 50) is outside world")) << r.out;
  m = writeMission(dir, "  start: [0.0, 0.0, 0]\n", "  - go: {node: 5}\n");
  r = runGnm({"mission", "check", m.string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r.out, "m.yaml:6: sim.start: start pose (0, 0) is inside an obstacle")) << r.out;
}

}  // namespace
}  // namespace gnm::test
