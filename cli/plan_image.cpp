// gnm plan MAP --to-image G.png: where a goal photo would be placed in the map, and whether the
// navigator would take it (GoalVoucher), without driving.
#include "cli/plan_image.h"

#include <filesystem>
#include <iomanip>
#include <opencv2/imgcodecs.hpp>

#include "core/errors.h"
#include "core/json_writer.h"
#include "mapping/map_store.h"
#include "policy/navigator_setup.h"
#include "robots/robot_catalog.h"

namespace gnm::cli {

int planToImage(CommandContext& ctx, const PlanImageArgs& a) {
  namespace fs = std::filesystem;
  if (!fs::exists(a.image)) throw InputError(a.image + ": no such goal image");
  const cv::Mat goal = cv::imread(a.image, cv::IMREAD_COLOR);
  if (goal.empty()) throw InputError(a.image + ": not an image OpenCV can read");
  std::string robot_name = a.robot, model = a.model;
  {
    const MapMetadata meta = MapStore::open(a.map, MapStore::Access::kRead).metadata();
    if (robot_name.empty()) robot_name = meta.robot;
    if (model.empty()) model = meta.model;
  }
  if (robot_name.empty()) throw InputError("--robot: the map does not name the robot that made it");
  if (model.empty()) throw InputError("--model: the map does not name the model that scored it");
  NavigatorSetup setup(a.map, model, RobotCatalog().load(robot_name), NavigatorOptions{});
  const GoalVouch v = setup.navigator().vouchGoalImage(goal);
  const TopoMap& map = setup.map();
  if (a.json) {
    JsonWriter j;
    j.beginObject().field("map", a.map).field("image", a.image);
    j.field("verdict", GoalVouch::verdictName(v.verdict)).field("accepted", v.accepted());
    j.field("node", static_cast<long long>(v.node)).field("distance", v.distance);
    j.field("explain", v.explain(map)).key("candidates").beginArray();
    for (const GoalCandidate& c : v.candidates) {
      j.beginObject().field("node", static_cast<long long>(c.node)).field("distance", c.distance);
      j.field("traversal", map.hasNode(c.node) ? map.node(c.node).traversal : -1);
      j.field("matches", c.view.matches).field("consistent", c.view.consistent);
      j.field("scaled", c.view.scaled).field("scale", c.view.scale).field("yaw", c.view.yaw);
      j.field("same_place", c.view.same_place).endObject();
    }
    j.endArray().endObject();
    ctx.out << j.str() << "\n";
  } else {
    ctx.out << a.image << ": " << GoalVouch::verdictName(v.verdict) << ": " << v.explain(map)
            << "\n";
    for (const GoalCandidate& c : v.candidates) {
      if (c.node < 0) continue;
      ctx.out << "  node " << std::setw(5) << c.node << "  traversal " << map.node(c.node).traversal
              << "  model " << std::fixed << std::setprecision(1) << c.distance << " steps  "
              << c.view.str() << "\n";
    }
  }
  return v.accepted() ? 0 : 1;
}

}  // namespace gnm::cli
