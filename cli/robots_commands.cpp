#include <cmath>
#include <iomanip>
#include <numbers>

#include "cli/command_context.h"
#include "core/json_writer.h"
#include "robots/robot_catalog.h"

namespace gnm::cli {
namespace {

void writeRobotJson(JsonWriter& j, const RobotConfig& r) {
  j.beginObject();
  j.field("name", r.name).field("description", r.description).field("file", r.file);
  j.field("drive", toString(r.drive)).field("max_v", r.max_v).field("max_w", r.max_w);
  j.field("frame_rate", r.frame_rate).field("max_acc", r.max_acc).field("max_alpha", r.max_alpha);
  j.field("velocity_lag", r.velocity_lag);
  j.key("geometry").beginObject().field("radius", r.geometry.radius);
  if (r.drive == DriveType::kAckermann)
    j.field("wheelbase", r.geometry.wheelbase).field("max_steer_deg", r.geometry.max_steer_deg);
  j.endObject();
  const CameraConfig& c = r.camera;
  j.key("camera").beginObject().field("width", c.width).field("height", c.height);
  j.field("model", toString(c.model)).field("fov_deg", c.fov_deg);
  j.field("mount_height", c.mount_height).field("pitch_deg", c.pitch_deg).field("yaw_deg", c.yaw_deg);
  j.key("offset").numbers({c.offset.x(), c.offset.y()}).endObject();
  j.key("controller").beginObject().field("type", r.controller.type);
  j.field("waypoint_index", r.controller.waypoint_index).endObject();
  j.key("driver").beginObject().field("type", r.driver.type);
  j.field("watchdog_timeout", r.driver.watchdog_timeout).endObject();
  j.field("metres_per_waypoint_unit", r.metresPerWaypointUnit());
  j.key("sources").beginArray();
  for (const auto& s : r.sources) j.value(s);
  j.endArray().endObject();
}

void printRobot(std::ostream& out, const RobotConfig& r) {
  const CameraConfig& c = r.camera;
  out << r.name << (r.description.empty() ? "" : "  - " + r.description) << "\n"
      << "  file          " << r.file << "\n"
      << "  drive         " << toString(r.drive) << "\n"
      << "  max_v         " << r.max_v << " m/s\n"
      << "  max_w         " << r.max_w << " rad/s\n"
      << "  frame_rate    " << r.frame_rate << " Hz  (one waypoint unit = max_v / frame_rate = "
      << r.metresPerWaypointUnit() << " m)\n"
      << "  limits        acc " << r.max_acc << " m/s^2, alpha " << r.max_alpha << " rad/s^2";
  if (r.velocity_lag > 0) out << ", velocity lag " << r.velocity_lag << " s";
  out << "\n  geometry      radius " << r.geometry.radius << " m";
  if (r.drive == DriveType::kAckermann)
    out << ", wheelbase " << r.geometry.wheelbase << " m, max steer " << r.geometry.max_steer_deg
        << " deg";
  out << "\n  camera        " << c.width << "x" << c.height << " " << toString(c.model) << ", fov "
      << c.fov_deg << " deg, height " << c.mount_height << " m, pitch " << c.pitch_deg
      << " deg, offset (" << c.offset.x() << ", " << c.offset.y() << ") m\n"
      << "  controller    " << r.controller.type << ", tracks waypoint "
      << r.controller.waypoint_index << "\n"
      << "  driver        " << r.driver.type << ", watchdog " << r.driver.watchdog_timeout << " s\n";
  for (const auto& s : r.sources) out << "  source        " << s << "\n";
}

}  // namespace

void registerRobotsCommands(CLI::App& app, CommandContext& ctx) {
  auto* robots = app.add_subcommand("robots", "List and inspect robot configurations");
  robots->require_subcommand(1);

  auto* list = robots->add_subcommand("list", "List the robot configurations that can be named");
  auto json_list = std::make_shared<bool>(false);
  list->add_flag("--json", *json_list, "Print JSON");
  list->callback([&ctx, json_list] {
    ctx.run = [&ctx, json_list] {
      RobotCatalog catalog;
      std::vector<RobotConfig> robots;
      for (const auto& f : catalog.files()) robots.push_back(RobotConfig::load(f));
      if (*json_list) {
        JsonWriter j;
        j.beginArray();
        for (const auto& r : robots) writeRobotJson(j, r);
        j.endArray();
        ctx.out << j.str() << "\n";
        return 0;
      }
      ctx.out << std::left << std::setw(14) << "NAME" << std::setw(14) << "DRIVE" << std::setw(8)
              << "MAX_V" << std::setw(8) << "MAX_W" << std::setw(6) << "HZ" << "CAMERA\n";
      for (const auto& r : robots) {
        std::ostringstream cam;
        cam << r.camera.width << "x" << r.camera.height << " " << toString(r.camera.model) << " "
            << r.camera.fov_deg << "deg @" << r.camera.mount_height << "m";
        ctx.out << std::left << std::setw(14) << r.name << std::setw(14) << toString(r.drive)
                << std::setw(8) << r.max_v << std::setw(8) << r.max_w << std::setw(6)
                << r.frame_rate << cam.str() << "\n";
      }
      return 0;
    };
  });

  auto* show = robots->add_subcommand("show", "Show one robot configuration, validated");
  auto target = std::make_shared<std::string>();
  auto json_show = std::make_shared<bool>(false);
  show->add_option("robot", *target, "A robot name (see `gnm robots list`) or a YAML file")
      ->required();
  show->add_flag("--json", *json_show, "Print JSON");
  show->callback([&ctx, target, json_show] {
    ctx.run = [&ctx, target, json_show] {
      const RobotConfig r = RobotCatalog().load(*target);
      if (*json_show) {
        JsonWriter j;
        writeRobotJson(j, r);
        ctx.out << j.str() << "\n";
      } else {
        printRobot(ctx.out, r);
      }
      return 0;
    };
  });
}

}  // namespace gnm::cli
