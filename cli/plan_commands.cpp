// gnm plan MAP --from A --to B: the subgoal sequence Dijkstra picks.
#include <iomanip>

#include "cli/command_context.h"
#include "cli/command_options.h"
#include "cli/plan_image.h"
#include "core/errors.h"
#include "core/json_writer.h"
#include "mapping/map_store.h"
#include "mapping/path_explanation.h"
#include "mapping/planner.h"

namespace gnm::cli {
namespace {

void writeNodeJson(JsonWriter& j, const MapNode& n) {
  j.beginObject().field("id", static_cast<long long>(n.id)).field("name", n.name);
  j.field("traversal", n.traversal).field("time", n.time).field("image", n.image);
  if (n.odometry) {
    j.key("odometry").numbers({n.odometry->x(), n.odometry->y(), n.odometry->yaw()});
  } else {
    j.key("odometry").null();
  }
  j.endObject();
}

}  // namespace

void registerPlanCommands(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand(
      "plan",
      "The subgoal sequence Dijkstra picks through a map (exit 1 when there is no path), or "
      "with --to-image where a goal photo would be placed (exit 1 when it would be refused)");
  auto dir = std::make_shared<std::string>();
  auto from = std::make_shared<std::string>();
  auto to = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  auto image = std::make_shared<PlanImageArgs>();
  cmd->add_option("map", *dir, "The map directory")->required();
  cmd->add_option("--from", *from, "Start node (id or name)");
  auto* to_opt = cmd->add_option("--to", *to, "Goal node (id or name)");
  cmd->add_option("--to-image", image->image,
                  "A goal photo: say which node it shows and whether the navigator would take it")
      ->excludes(to_opt);
  cmd->add_option("--model", image->model,
                  "With --to-image: the model bundle (default: the one that scored the map)");
  cmd->add_option("--robot", image->robot,
                  "With --to-image: the robot's camera (default: the robot that recorded the map)");
  addJsonFlag(cmd, *json);
  cmd->callback([&ctx, dir, from, to, json, image] {
    ctx.run = [&ctx, dir, from, to, json, image] {
      if (!image->image.empty()) {
        image->map = *dir;
        image->json = *json;
        return planToImage(ctx, *image);
      }
      if (from->empty() || to->empty())
        throw InputError("give --from A and --to B, or --to-image G.png");
      MapStore store = MapStore::open(*dir);
      const TopoMap map = store.load();
      const NodeId a = map.resolve(*from), b = map.resolve(*to);
      const auto path = Planner(map).plan(a, b);
      if (*json) {
        JsonWriter j;
        j.beginObject().field("map", *dir).field("from", static_cast<long long>(a));
        j.field("to", static_cast<long long>(b)).field("found", path.has_value());
        if (path) {
          j.field("cost", path->cost).key("nodes").beginArray();
          for (NodeId id : path->nodes) writeNodeJson(j, map.node(id));
          j.endArray().key("edges").beginArray();
          for (const auto& e : path->edges) {
            j.beginObject().field("from", static_cast<long long>(e.from));
            j.field("to", static_cast<long long>(e.to)).field("distance", e.distance);
            j.field("kind", toString(e.kind)).field("model", e.model);
            if (e.pose) {
              const Pose2& p = e.pose->to_in_from;
              j.key("pose").beginObject().field("x", p.x()).field("y", p.y());
              j.field("yaw", p.yaw()).field("sd_xy", e.pose->sd_xy);
              j.field("sd_yaw", e.pose->sd_yaw).endObject();
            }
            j.endObject();
          }
          j.endArray();
        }
        j.endObject();
        ctx.out << j.str() << "\n";
        return path ? 0 : 1;
      }
      if (!path) {
        ctx.out << *dir << ": " << explainNoPath(map, a, b) << "\n";
        return 1;
      }
      ctx.out << "path " << a << " -> " << b << ": " << path->nodes.size() << " nodes, "
              << path->edges.size() << " edges, predicted " << std::fixed << std::setprecision(2)
              << path->cost << " steps\n";
      for (std::size_t i = 0; i < path->nodes.size(); ++i) {
        const MapNode& n = map.node(path->nodes[i]);
        ctx.out << "  " << std::setw(6) << n.id;
        if (i > 0) {
          const MapEdge& e = path->edges[i - 1];
          ctx.out << "  +" << std::setw(6) << e.distance << "  " << std::left << std::setw(8)
                  << toString(e.kind) << std::right;
        } else {
          ctx.out << "  " << std::setw(7) << "start"
                  << "  " << std::setw(8) << "";
        }
        ctx.out << "  traversal " << n.traversal;
        if (!n.name.empty()) ctx.out << "  " << n.name;
        ctx.out << "\n";
      }
      return 0;
    };
  });
}

}  // namespace gnm::cli
