#include <chrono>
#include <cmath>
#include <iomanip>
#include <numbers>

#include "app/interrupt_scope.h"
#include "cli/command_context.h"
#include "cli/command_options.h"
#include "core/errors.h"
#include "core/json_writer.h"
#include "robots/robot_catalog.h"
#include "robots/robot_factory.h"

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
  j.field("mount_height", c.mount_height)
      .field("pitch_deg", c.pitch_deg)
      .field("yaw_deg", c.yaw_deg);
  j.key("offset").numbers({c.offset.x(), c.offset.y()}).endObject();
  j.key("controller").beginObject().field("type", r.controller.type);
  j.field("waypoint_index", r.controller.waypoint_index).endObject();
  j.key("driver").beginObject().field("type", r.driver.type);
  j.field("watchdog_timeout", r.driver.watchdog_timeout).endObject();
  const OdometryConfig& o = r.odometry;
  j.key("odometry").beginObject().field("source", toString(o.source));
  j.field("scale_error", o.scale_error).field("yaw_scale_error", o.yaw_scale_error);
  j.field("yaw_drift", o.yaw_drift).field("slip_per_sqrt_m", o.slip_per_sqrt_m);
  j.field("heading_walk_per_sqrt_m", o.heading_walk_per_sqrt_m);
  j.field("turn_walk_per_sqrt_rad", o.turn_walk_per_sqrt_rad);
  j.field("sees_actuation_bias", o.sees_actuation_bias);
  j.field("from_file", r.odometry_from_file).endObject();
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
      << "  frame_rate    " << r.frame_rate
      << " Hz  (one waypoint unit = max_v / frame_rate = " << r.metresPerWaypointUnit() << " m)\n"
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
      << "  driver        " << r.driver.type << ", watchdog " << r.driver.watchdog_timeout << " s\n"
      << "  odometry      " << r.odometry.describe()
      << (r.odometry_from_file ? ""
                               : std::string(" (default for a ") + toString(r.drive) + " base)")
      << "\n";
  for (const auto& s : r.sources) out << "  source        " << s << "\n";
}

// ---- gnm robots check: connect with the config's driver, read frames, stop.

// Fewer frames per second than this share of frame_rate is a camera too slow for the config.
constexpr double kMinRateShare = 0.8;

struct CheckReport {
  std::string failed_part;  // empty when healthy
  std::string reason;
  double connect_s = 0;
  int frames_wanted = 0;
  int frames = 0;
  double rate = 0;
  int width = 0, height = 0;
  Pose2 odometry_first, odometry_last;
  std::vector<RobotEvent> events;
  bool stopped = false;
};

const char* kindName(RobotEvent::Kind k) {
  return k == RobotEvent::Kind::kFault       ? "fault"
         : k == RobotEvent::Kind::kCollision ? "collision"
                                             : "info";
}

CheckReport checkRobot(const RobotConfig& config, int frames_wanted,
                       const app::InterruptScope& interrupt) {
  CheckReport rep;
  rep.frames_wanted = frames_wanted;
  auto robot = makeRobot(config, nullptr);  // bad config: InputError, exit 2
  const auto fail = [&](const std::string& part, const std::string& why) {
    if (rep.failed_part.empty()) {
      rep.failed_part = part;
      rep.reason = why;
    }
  };
  const auto t0 = std::chrono::steady_clock::now();
  try {
    robot->start();
  } catch (const RobotFault& e) {
    fail("connect", e.what());
    return rep;
  }
  rep.connect_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // A frame may take a few periods to come, never more than a couple of seconds.
  const double frame_timeout = std::max(2.0, 5.0 / config.frame_rate);
  double first_stamp = 0, last_stamp = 0;
  try {
    while (rep.frames < frames_wanted && !interrupt.requested()) {
      robot->command(VelocityCommand::zero());  // keeps the watchdog fed, moves nothing
      const auto f = robot->nextFrame(frame_timeout);
      for (auto& e : robot->pollEvents()) rep.events.push_back(e);
      if (!f) {
        fail("camera", "no frame within " + std::to_string(frame_timeout).substr(0, 4) + " s");
        break;
      }
      if (rep.frames == 0) {
        first_stamp = f->stamp;
        rep.odometry_first = f->odometry;
        rep.width = f->image.cols;
        rep.height = f->image.rows;
      }
      last_stamp = f->stamp;
      rep.odometry_last = robot->odometry();
      ++rep.frames;
    }
  } catch (const RobotFault& e) {
    fail("robot", e.what());
  }
  if (interrupt.requested()) fail("check", "interrupted (Ctrl-C)");
  if (rep.frames > 1 && last_stamp > first_stamp)
    rep.rate = (rep.frames - 1) / (last_stamp - first_stamp);
  if (rep.failed_part.empty() && rep.frames > 1 && rep.rate < kMinRateShare * config.frame_rate) {
    std::ostringstream why;
    why << std::fixed << std::setprecision(1) << rep.rate << " frames/s, under "
        << kMinRateShare * 100 << "% of frame_rate " << config.frame_rate;
    fail("camera", why.str());
  }
  if (rep.failed_part.empty() &&
      (rep.width != config.camera.width || rep.height != config.camera.height))
    fail("camera", "images are " + std::to_string(rep.width) + "x" + std::to_string(rep.height) +
                       ", the config says " + std::to_string(config.camera.width) + "x" +
                       std::to_string(config.camera.height));
  robot->command(VelocityCommand::zero());
  robot->stop();
  rep.stopped = true;
  for (auto& e : robot->pollEvents()) rep.events.push_back(e);
  for (const auto& e : rep.events)
    if (e.kind == RobotEvent::Kind::kFault) fail("robot", e.message);
  return rep;
}

void writeCheckJson(JsonWriter& j, const RobotConfig& r, const CheckReport& rep) {
  j.beginObject().field("robot", r.name).field("file", r.file).field("driver", r.driver.type);
  j.field("healthy", rep.failed_part.empty());
  if (!rep.failed_part.empty()) j.field("failed", rep.failed_part).field("reason", rep.reason);
  j.field("connect_s", rep.connect_s);
  j.key("camera").beginObject().field("frames", rep.frames).field("wanted", rep.frames_wanted);
  j.field("rate", rep.rate).field("config_rate", r.frame_rate);
  j.field("width", rep.width).field("height", rep.height).endObject();
  j.key("odometry").beginObject();
  j.key("first").numbers(
      {rep.odometry_first.x(), rep.odometry_first.y(), rep.odometry_first.yaw()});
  j.key("last").numbers({rep.odometry_last.x(), rep.odometry_last.y(), rep.odometry_last.yaw()});
  j.endObject();
  j.key("events").beginArray();
  for (const auto& e : rep.events)
    j.beginObject().field("kind", kindName(e.kind)).field("message", e.message).endObject();
  j.endArray().field("stopped", rep.stopped).endObject();
}

void printCheck(std::ostream& out, const RobotConfig& r, const CheckReport& rep) {
  out << std::fixed << std::setprecision(2);
  out << r.name << " (" << r.driver.type << " driver, " << r.file << ")\n";
  if (rep.failed_part == "connect") {
    out << "  connect   FAILED: " << rep.reason << "\n";
  } else {
    out << "  connect   ok in " << rep.connect_s << " s\n"
        << "  camera    " << rep.frames << "/" << rep.frames_wanted << " frames, "
        << std::setprecision(1) << rep.rate << " Hz (frame_rate " << r.frame_rate << "), "
        << rep.width << "x" << rep.height << "\n"
        << std::setprecision(3) << "  odometry  (" << rep.odometry_last.x() << ", "
        << rep.odometry_last.y() << ", " << rep.odometry_last.yaw() << ")\n";
    out << "  events    " << (rep.events.empty() ? "none" : "") << "\n";
    for (const auto& e : rep.events) out << "    " << kindName(e.kind) << ": " << e.message << "\n";
    out << "  stop      " << (rep.stopped ? "zero velocity sent, robot stopped" : "-") << "\n";
  }
  if (rep.failed_part.empty()) {
    out << "healthy\n";
  } else {
    out << "NOT healthy: " << rep.failed_part << ": " << rep.reason << "\n";
  }
}

}  // namespace

void registerRobotsCommands(CLI::App& app, CommandContext& ctx) {
  auto* robots = addCommandGroup(app, "robots", "List and inspect robot configurations");

  auto* list = robots->add_subcommand("list", "List the robot configurations that can be named");
  auto json_list = std::make_shared<bool>(false);
  addJsonFlag(list, *json_list);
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
              << "MAX_V" << std::setw(8) << "MAX_W" << std::setw(6) << "HZ"
              << "CAMERA\n";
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
  addJsonFlag(show, *json_show);
  show->callback([&ctx, target, json_show] {
    ctx.run = [&ctx, target, json_show] {
      const RobotConfig r = RobotCatalog().load(*target);
      validateDriver(r);  // the driver's own keys, as `robots check` reads them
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

  auto* check = robots->add_subcommand(
      "check", "Connect to a robot with its driver, read frames, report rates, send zero, stop");
  auto check_target = std::make_shared<std::string>();
  auto check_frames = std::make_shared<int>(20);
  auto json_check = std::make_shared<bool>(false);
  check->add_option("robot", *check_target, "A robot name or YAML file with a hardware driver")
      ->required();
  check->add_option("--frames", *check_frames, "Frames to read")
      ->default_val(20)
      ->check(CLI::Range(1, 100000));
  addJsonFlag(check, *json_check);
  check->callback([&ctx, check_target, check_frames, json_check] {
    ctx.run = [&ctx, check_target, check_frames, json_check] {
      const RobotConfig r = RobotCatalog().load(*check_target);
      const app::InterruptScope interrupt;
      const CheckReport rep = checkRobot(r, *check_frames, interrupt);
      if (*json_check) {
        JsonWriter j;
        writeCheckJson(j, r, rep);
        ctx.out << j.str() << "\n";
      } else {
        printCheck(ctx.out, r, rep);
      }
      return rep.failed_part.empty() ? 0 : 1;
    };
  });
}

}  // namespace gnm::cli
