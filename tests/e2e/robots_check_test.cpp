// gnm robots check and gnm map record with hardware drivers: the test bridge (a real process)
// and a Tello address where nothing answers.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "tests/support/run_gnm.h"

namespace gnm::test {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

std::string robotFile(const std::filesystem::path& dir, const std::string& name,
                      const std::string& driver) {
  const auto path = dir / (name + ".yaml");
  writeFile(path,
            "name: " + name +
                "\n"
                "drive: differential\nmax_v: 0.4\nmax_w: 1.0\nframe_rate: 10\n"
                "geometry: {radius: 0.2}\n"
                "camera: {width: 32, height: 24, model: pinhole, fov_deg: 90, mount_height: 0.3}\n"
                "driver:\n" +
                driver);
  return path.string();
}

std::string bridgeDriver(const std::filesystem::path& dir, const std::string& extra = "") {
  std::filesystem::create_directories(dir / "frames");
  return "  type: process\n  command: " GNM_PYTHON "\n  args: [" +
         sourcePath("tests/robots/bridges/test_bridge.py") + ", --log, " +
         (dir / "bridge.log").string() + ", --frames, " + (dir / "frames").string() + extra +
         "]\n  startup_timeout: 3\n";
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int lineCount(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

TEST(RobotsCheck, AHealthyBridgeReportsRateSizeAndStops) {
  const auto dir = tempDir("check_ok");
  const std::string robot = robotFile(dir, "bench", bridgeDriver(dir));
  RunResult r = runGnm({"robots", "check", robot, "--frames", "10"});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("10/10 frames"));
  EXPECT_THAT(r.out, HasSubstr("32x24"));
  EXPECT_THAT(r.out, HasSubstr("healthy"));
  EXPECT_THAT(r.out, Not(HasSubstr("NOT healthy")));
  const std::string log = readText((dir / "bridge.log").string());
  EXPECT_THAT(log, HasSubstr("cmd 0.0000 0.0000 0.0000"));
  EXPECT_THAT(log, HasSubstr("stop\n"));
  EXPECT_THAT(log, HasSubstr("quit\n"));

  r = runGnm({"robots", "check", robot, "--frames", "5", "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("\"healthy\":true"));
  EXPECT_THAT(r.out, HasSubstr("\"frames\":5"));
}

TEST(RobotsCheck, ABridgeThatDiesIsUnhealthy) {
  const auto dir = tempDir("check_dies");
  const std::string robot = robotFile(dir, "bench", bridgeDriver(dir, ", --die-after, 3"));
  const RunResult r = runGnm({"robots", "check", robot, "--frames", "30"});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("NOT healthy: robot: bench: the bridge"));
  EXPECT_THAT(r.out, HasSubstr("exited with status 3; robot stopped"));
}

TEST(RobotsCheck, ABridgeThatDoesNotExistIsBadInput) {
  const auto dir = tempDir("check_missing");
  const std::string robot =
      robotFile(dir, "bench", "  type: process\n  command: ./no-such-bridge\n");
  const RunResult r = runGnm({"robots", "check", robot});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("gnm: error: "));
  EXPECT_THAT(r.out, HasSubstr("no-such-bridge"));
  EXPECT_THAT(r.out, HasSubstr("No such file or directory"));
  EXPECT_EQ(lineCount(r.out), 1) << r.out;
}

TEST(RobotsCheck, AnUnknownDriverTypeIsBadInput) {
  const auto dir = tempDir("check_type");
  const std::string robot = robotFile(dir, "bench", "  type: roomba\n");
  const RunResult r = runGnm({"robots", "check", robot});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("bench.yaml:9: driver.type"));
  EXPECT_EQ(lineCount(r.out), 1) << r.out;
}

TEST(RobotsCheck, ATelloThatDoesNotAnswerFailsToConnect) {
  const auto dir = tempDir("check_tello");
  // Loopback port 9 (discard): nothing answers there.
  const std::string robot =
      robotFile(dir, "tello",
                "  type: tello\n  address: 127.0.0.1\n  command_port: 9\n  state_port: 18890\n"
                "  response_timeout: 0.5\n");
  const RunResult r = runGnm({"robots", "check", robot});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("connect   FAILED"));
  EXPECT_THAT(r.out, HasSubstr("did not answer 'command' within 0.5 s"));
}

// Teleop on hardware: a recording through the process driver, no --sim.
TEST(MapRecordOnHardware, RecordsThroughTheBridgeAndClosesTheMapOnAFault) {
  const auto dir = tempDir("record_hw");
  const std::string robot = robotFile(dir, "bench", bridgeDriver(dir));
  const auto path = dir / "drive.yaml";
  writeFile(path,
            "format: gnm-teleop-path/1\nsegments:\n"
            "  - {v: 0.3, w: 0.0, duration: 1.5}\n  - {v: 0.2, w: 0.5, duration: 1.0}\n");
  const std::string map = (dir / "map").string();
  RunResult r = runGnm({"map", "record", "--robot", robot, "--teleop", "path:" + path.string(),
                        "--out", map, "--dt", "0.5"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("recorded traversal 0"));
  r = runGnm({"map", "info", map, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("\"robot\":\"bench\""));
  EXPECT_THAT(readText((dir / "bridge.log").string()), HasSubstr("cmd 0.3000 0.0000 0.0000"));

  // The bridge dies mid-recording: exit 1 with the reason, the map is intact.
  const std::string dying = robotFile(dir, "dying", bridgeDriver(dir, ", --die-after, 12"));
  const std::string map2 = (dir / "map2").string();
  r = runGnm({"map", "record", "--robot", dying, "--teleop", "path:" + path.string(), "--out", map2,
              "--dt", "0.3"});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("exited with status 3; robot stopped"));
  r = runGnm({"map", "check", map2});
  EXPECT_EQ(r.exit_code, 0) << r.out;
}

}  // namespace
}  // namespace gnm::test
