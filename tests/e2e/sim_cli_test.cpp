// `gnm sim ...` end to end: generate a world, inspect it, render a robot's view to a PNG that is
// read back, plan a route and drive it, and the bad inputs (exit 2, one clear line).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "tests/support/run_gnm.h"

namespace gnm::test {
namespace {

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// One small world per test binary run, shared by the tests below.
const std::string& smallWorld() {
  static const std::string path = [] {
    const auto dir = tempDir("sim_cli_world");
    const std::string p = (dir / "office.ot").string();
    const RunResult r = runGnm({"sim", "world", "generate", "--style", "office", "--seed", "4",
                                "--size", "9x7", "--out", p});
    EXPECT_EQ(r.exit_code, 0) << r.out;
    return p;
  }();
  return path;
}

TEST(SimCli, GenerateIsDeterministicBySeed) {
  const auto dir = tempDir("sim_cli_generate");
  auto gen = [&](const std::string& name, const std::string& seed) {
    const std::string p = (dir / name).string();
    const RunResult r = runGnm({"sim", "world", "generate", "--style", "corridors", "--seed", seed,
                                "--size", "8x8", "--out", p});
    EXPECT_EQ(r.exit_code, 0) << r.out;
    EXPECT_NE(r.out.find("corridors world, seed " + seed), std::string::npos) << r.out;
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  const std::string a = gen("a.ot", "9"), b = gen("b.ot", "9"), c = gen("c.ot", "10");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, b) << "same seed, same file";
  EXPECT_NE(a, c);
}

TEST(SimCli, InfoReportsBoundsAndAFreeStart) {
  RunResult r = runGnm({"sim", "world", "info", "--world", smallWorld(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("\"resolution\":0.05"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"max_x\":9"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"free_start\":["), std::string::npos) << r.out;
  r = runGnm({"sim", "world", "info", "--world", smallWorld()});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("free start"), std::string::npos) << r.out;
}

TEST(SimCli, RenderWritesThePngTheRobotSees) {
  const auto dir = tempDir("sim_cli_render");
  const std::string out = (dir / "view.png").string();
  // The world's free start pose, from info.
  const RunResult info =
      runGnm({"sim", "world", "info", "--world", smallWorld(), "--robot", "locobot", "--json"});
  const auto at = info.out.find("\"free_start\":[");
  ASSERT_NE(at, std::string::npos) << info.out;
  const std::string pose = info.out.substr(at + 14, info.out.find(']', at) - at - 14);
  RunResult r = runGnm({"sim", "world", "render", "--world", smallWorld(), "--robot", "locobot",
                        "--pose", pose, "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const cv::Mat img = cv::imread(out);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 160);
  EXPECT_EQ(img.rows, 120);
  cv::Scalar mean, stddev;
  cv::meanStdDev(img, mean, stddev);
  EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 20.0) << "a picture, not a flat colour";
  // With degradations: same size, a different (darker) picture.
  const std::string dark = (dir / "dark.png").string();
  r = runGnm({"sim", "world", "render", "--world", smallWorld(), "--robot", "locobot", "--pose",
              pose, "--out", dark, "--exposure", "-1", "--image-noise", "5", "--camera-pitch-delta",
              "10"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("degradations: camera_pitch_delta_deg 10"), std::string::npos) << r.out;
  const cv::Mat d = cv::imread(dark);
  ASSERT_EQ(d.size(), img.size());
  EXPECT_LT(cv::mean(d)[1], cv::mean(img)[1]);
}

TEST(SimCli, RouteDriveAndView) {
  const auto dir = tempDir("sim_cli_route");
  const std::string route = (dir / "route.yaml").string(), log = (dir / "drive.csv").string(),
                    top = (dir / "top.png").string();
  RunResult r =
      runGnm({"sim", "world", "route", "--world", smallWorld(), "--robot", "locobot", "--length",
              "6", "--seed", "2", "--iterations", "1500", "--out", route, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("\"min_clearance\":"), std::string::npos) << r.out;
  r = runGnm({"sim", "drive", "--world", smallWorld(), "--robot", "locobot", "--teleop",
              "path:" + route, "--log", log});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("reached the end of the path"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" 0 collisions"), std::string::npos) << r.out;
  r = runGnm({"sim", "world", "view", "--world", smallWorld(), "--trajectory", log, "--out", top});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const cv::Mat img = cv::imread(top);
  ASSERT_FALSE(img.empty());
  EXPECT_GE(std::max(img.cols, img.rows), 800);
}

struct Bad {
  const char* name;
  std::vector<std::string> args;
  const char* says;
};

TEST(SimCli, BadInputExitsTwoWithOneClearLine) {
  const auto dir = tempDir("sim_cli_bad");
  writeFile(dir / "corrupt.ot",
            "# Octomap OcTree file\nid ColorOcTree\nsize 99\nres 0.05\ndata\nxx");
  writeFile(
      dir / "wide.yaml",
      "name: wide\ndrive: differential\nmax_v: 0.5\nmax_w: 1\nframe_rate: 4\ngeometry: {radius: "
      "0.2}\n"
      "camera: {width: 2048, height: 1536, model: pinhole, fov_deg: 90, mount_height: 0.4}\n");
  const std::string w = smallWorld(), corrupt = (dir / "corrupt.ot").string(),
                    wide = (dir / "wide.yaml").string();
  const std::vector<Bad> cases = {
      {"missing world",
       {"sim", "world", "info", "--world", (dir / "none.ot").string()},
       "does not exist"},
      {"corrupt world", {"sim", "world", "info", "--world", corrupt}, "corrupt.ot"},
      {"start outside",
       {"sim", "world", "render", "--world", w, "--robot", "locobot", "--pose", "50,50,0", "--out",
        (dir / "x.png").string()},
       "outside world"},
      {"start in obstacle",
       {"sim", "drive", "--world", w, "--robot", "locobot", "--start", "0.05,0.05,0", "--teleop",
        "keyboard"},
       "inside an obstacle"},
      {"camera too big",
       {"sim", "world", "render", "--world", w, "--robot", wide, "--pose", "4.5,3.5,0", "--out",
        (dir / "x.png").string()},
       "wide.yaml: camera.width"},
      {"bad pose",
       {"sim", "world", "render", "--world", w, "--robot", "locobot", "--pose", "1,2", "--out",
        (dir / "x.png").string()},
       "x,y,yaw"},
      {"bad style",
       {"sim", "world", "generate", "--style", "castle", "--out", (dir / "x.ot").string()},
       "castle"},
      {"bad teleop",
       {"sim", "drive", "--world", w, "--robot", "locobot", "--teleop", "mouse"},
       "keyboard | joystick"},
      {"no joystick",
       {"sim", "drive", "--world", w, "--robot", "locobot", "--teleop",
        "joystick:/dev/input/js-none"},
       "/dev/input/js-none"},
      {"bad degradation",
       {"sim", "world", "render", "--world", w, "--robot", "locobot", "--pose", "4.5,3.5,0",
        "--out", (dir / "x.png").string(), "--steer-scale", "2"},
       "steer_scale"},
  };
  for (const Bad& c : cases) {
    SCOPED_TRACE(c.name);
    const RunResult r = runGnm(c.args);
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_NE(r.out.find(c.says), std::string::npos) << r.out;
    EXPECT_EQ(lines(r.out), 1) << r.out;
  }
  // No route where the ends are not connected: a failure (1), not bad input.
  const RunResult nr = runGnm({"sim", "world", "route", "--world", w, "--robot", "atv", "--length",
                               "5", "--out", (dir / "r.yaml").string()});
  EXPECT_EQ(nr.exit_code, 1) << nr.out;
}

}  // namespace
}  // namespace gnm::test
