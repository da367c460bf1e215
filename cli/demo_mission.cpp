// gnm demo --mission: the shipped patrol (examples/missions/office_patrol.yaml) from nothing, in a
// fresh folder: its world, its map recorded out and back, the mission run, one picture.
#include "cli/demo_mission.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/image_file.h"
#include "cli/run_paths.h"
#include "cli/self_process.h"
#include "core/errors.h"
#include "core/json_writer.h"
#include "policy/run_log.h"
#include "robots/robot_catalog.h"
#include "robots/sim/top_view.h"
#include "robots/sim/world.h"

namespace gnm::cli {
namespace {
namespace fs = std::filesystem;

// The header's recipe (examples/missions/office_patrol.yaml; tests/e2e/docs_commands_test.cpp
// runs it there): the office world is the generator's seed 3 at 12 x 10 m (byte for byte
// examples/worlds/office.ot), the outbound and the return are scripted routes recorded one frame a
// second, and the node numbers below are those recordings' (they do not depend on the model).
const std::string kRobot = "locobot";  // the header records with it, the mission drives it
const std::vector<std::string> kWorld = {"--style", "office", "--seed", "3", "--size", "12x10"};
const std::vector<std::string> kOutbound = {"--from", "2.5,5.3", "--to", "7.5,1.2"};
const std::vector<std::string> kReturn = {"--from", "7.5,1.2", "--to", "2.45,5.6"};
const std::string kOutboundStart = "2.5,5.3,1.93", kReturnStart = "7.5,1.2,-0.31";
const std::string kRouteMargin = "0.15", kRecordDt = "1";
// Names the door, joins the outbound's end to the return's start and the return's end to node 0.
const std::string kMapEdits = "name 15 door; add edge 45 46 4; add edge 92 0 4; save";
const std::string kGoalImage = "images/000034.png";  // a frame in the room beyond the door
const std::string kMissionFile =
    std::string(GNM_SOURCE_DIR) + "/examples/missions/office_patrol.yaml";

// BGR colours for the go steps' paths, in turn.
const std::vector<cv::Scalar> kPalette = {{40, 200, 255}, {230, 120, 40}, {60, 180, 60},
                                          {200, 60, 200}, {40, 60, 230},  {160, 160, 40}};

std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// Every step's time_limit (and the default) set to `limit`, through repeats.
void setTimeLimits(YAML::Node steps, double limit) {
  for (YAML::Node s : steps) {
    if (s["time_limit"]) s["time_limit"] = limit;
    if (s["steps"]) setTimeLimits(s["steps"], limit);
  }
}

// The shipped patrol, pointed at this folder's world, map and the model, written to `to`.
void writeMission(const fs::path& to, const fs::path& out, const DemoMissionArgs& a) {
  YAML::Node m = YAML::LoadFile(kMissionFile);
  m["map"] = fs::absolute(out / "map").string();
  m["model"] = fs::absolute(a.model).string();
  m["sim"]["world"] = fs::absolute(out / "world.ot").string();
  if (a.seed) m["sim"]["seed"] = *a.seed;
  if (a.time_limit) {
    m["defaults"]["time_limit"] = *a.time_limit;
    setTimeLimits(m["steps"], *a.time_limit);
  }
  YAML::Emitter e;
  e << m;
  std::ofstream f(to);
  f << "# examples/missions/office_patrol.yaml, on the files gnm demo --mission made here\n"
    << e.c_str() << "\n";
  if (!f) throw InputError(to.string() + ": cannot write the mission there");
}

// Every go attempt's true path on the world's floor plan, one colour each, with a legend; the
// robot's footprint where each ended.
cv::Mat drawPatrol(const fs::path& world_file, const fs::path& runs, double robot_radius) {
  std::vector<fs::path> logs;
  for (const auto& e : fs::directory_iterator(runs))
    if (fs::exists(e.path() / RunLog::kMetaFile)) logs.push_back(e.path());
  std::sort(logs.begin(), logs.end());
  const sim::World world = sim::World::load(world_file.string());
  sim::TopView::Options opt;
  opt.pixels_per_metre = 50;
  sim::TopView view(world, opt);
  std::vector<std::pair<std::string, cv::Scalar>> legend;
  for (std::size_t i = 0; i < logs.size(); ++i) {
    const RunLogData d = RunLog::read(logs[i]);
    const cv::Scalar c = kPalette[i % kPalette.size()];
    const auto path = truePoints(d);
    if (path.size() > 1) view.drawPath(path, c, 2);
    const auto last = std::find_if(d.steps.rbegin(), d.steps.rend(),
                                   [](const RunLogStep& s) { return s.true_pose.has_value(); });
    if (last != d.steps.rend()) view.drawPose(*last->true_pose, robot_radius, c);
    // An image goal by its file name: the full path would run off the picture.
    const std::string goal = d.meta.goal_kind == "image"
                                 ? fs::path(d.meta.goal_value).filename().string()
                                 : d.meta.goal_value;
    legend.push_back(
        {logs[i].filename().string() + ": " + d.meta.goal_kind + " " + goal + ", " + d.meta.outcome,
         c});
  }
  constexpr int kLine = 18;
  const cv::Mat& plan = view.image();
  cv::Mat framed(plan.rows + kLine * static_cast<int>(legend.size() + 1), std::max(plan.cols, 420),
                 CV_8UC3, cv::Scalar(30, 30, 30));
  plan.copyTo(framed(cv::Rect(0, 0, plan.cols, plan.rows)));
  int y = plan.rows + kLine - 4;
  for (const auto& [text, colour] : legend) {
    cv::putText(framed, text, {6, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv::LINE_AA);
    y += kLine;
  }
  return framed;
}

}  // namespace

int demoMission(CommandContext& ctx, const DemoMissionArgs& a) {
  if (!fs::exists(a.model)) throw InputError(a.model + ": no model there; give --model M.yaml");
  const fs::path out = a.out;
  if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out)))
    throw InputError(out.string() + ": exists and is not empty; give a new --out DIR");
  fs::create_directories(out);
  const fs::path log = out / "demo.log", world = out / "world.ot", map = out / "map";
  const fs::path runs = out / "runs", mission = out / "office_patrol.yaml";
  auto step = [&](const std::string& what, const std::vector<std::string>& args) {
    if (!a.json) std::fprintf(stderr, "demo: %s\n", what.c_str());
    runSelf(args, log, what);
  };
  const std::vector<std::string> robot = {"--robot", kRobot};
  step("world: the office, generated (" + world.string() + ")",
       cat(cat({"sim", "world", "generate"}, kWorld), {"--out", world.string()}));
  for (const auto& [name, route] : {std::pair{"out", kOutbound}, std::pair{"back", kReturn}})
    step(std::string("route ") + name + ": planned through the door",
         cat(cat(cat({"sim", "world", "route", "--world", world.string()}, robot), route),
             {"--margin", kRouteMargin, "--out",
              (out / ("route_" + std::string(name) + ".yaml")).string()}));
  const std::vector<std::string> record = cat({"map", "record", "--sim", world.string()}, robot);
  step("record the outbound (traversal 0)",
       cat(record, {"--teleop", "path:" + (out / "route_out.yaml").string(), "--start",
                    kOutboundStart, "--out", map.string(), "--dt", kRecordDt}));
  step("record the return (traversal 1, --append)",
       cat(record, {"--teleop", "path:" + (out / "route_back.yaml").string(), "--start",
                    kReturnStart, "--out", map.string(), "--dt", kRecordDt, "--append"}));
  step("edit: " + kMapEdits, {"map", "edit", map.string(), "-c", kMapEdits});
  fs::copy_file(map / kGoalImage, out / "office_goal.png");
  step("prune with " + a.model, {"map", "prune", map.string(), "--model", a.model});
  step("link with " + a.model, {"map", "link", map.string(), "--model", a.model});
  writeMission(mission, out, a);
  if (!a.json) std::fprintf(stderr, "demo: run the patrol (%s)\n", mission.c_str());
  std::vector<std::string> run = {"mission", "run", mission.string(), "--log", runs.string()};
  if (a.json) run.push_back("--json");
  std::fflush(stdout);
  ctx.out << std::flush;
  const int rc = runSelfStatus(run, "", "the patrol");
  if (rc != 0 && rc != 1)
    throw std::runtime_error("demo: the patrol exited " + std::to_string(rc) +
                             " (its mission: " + mission.string() + ")");
  const fs::path picture = out / "patrol.png";
  app::writeImageFile(picture.string(),
                      drawPatrol(world, runs, RobotCatalog().load(kRobot).geometry.radius));
  if (a.json) {
    JsonWriter j;
    j.beginObject().field("event", "demo").field("completed", rc == 0);
    j.field("picture", picture.string()).field("out", out.string()).endObject();
    ctx.out << j.str() << "\n";
  } else {
    ctx.out << "demo: the patrol " << (rc == 0 ? "COMPLETED, every step ok" : "NOT COMPLETED")
            << "\n  picture " << picture.string() << " (every go step's path)\n  files   "
            << out.string()
            << " (world.ot, route_*.yaml, map/, office_goal.png, office_patrol.yaml, runs/, "
               "demo.log)\n";
  }
  return rc;
}

}  // namespace gnm::cli
