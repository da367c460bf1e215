// gnm sim world generate|info|render|view|route and gnm sim drive: the simulator's tools.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "app/image_file.h"
#include "app/interrupt_scope.h"
#include "app/robot_from_flags.h"
#include "app/teleop_drive.h"
#include "cli/command_context.h"
#include "cli/command_options.h"
#include "core/errors.h"
#include "core/json_writer.h"
#include "robots/robot_catalog.h"
#include "robots/robot_factory.h"
#include "robots/sim/ground_truth.h"
#include "robots/sim/occupancy_map.h"
#include "robots/sim/renderer.h"
#include "robots/sim/route_planner.h"
#include "robots/sim/sim_options.h"
#include "robots/sim/sim_robot.h"
#include "robots/sim/top_view.h"
#include "robots/sim/world.h"
#include "robots/sim/world_generator.h"
#include "robots/teleop/make_teleop.h"
#include "robots/teleop/path_teleop.h"
#include "robots/teleop/teleop_path.h"

namespace gnm::cli {
namespace {

using sim::World;

// A radius for "a free start pose" when no robot is named: a typical indoor base.
constexpr double kDefaultInfoRadius = 0.3;

std::string fmt(double v, int precision = 3) {
  std::ostringstream os;
  os << std::setprecision(precision) << v;
  return os.str();
}

std::string poseText(const Pose2& p) {
  return "(" + fmt(p.x()) + ", " + fmt(p.y()) + ", " + fmt(p.yaw()) + ")";
}

// The degradation flags shared by render and drive; flags override a --degradations file.
struct DegradationFlags {
  std::string file;
  std::optional<double> steer_scale, height, pitch, yaw, curvature, drop, noise, blur, exposure;

  void add(CLI::App* app) {
    app->add_option("--degradations", file,
                    "YAML file of degradations (keys as the flags, with underscores)");
    app->add_option("--steer-scale", steer_scale, "Steering clipped: max_w times this, in (0, 1]");
    app->add_option("--camera-height-delta", height, "Camera viewpoint moved: metres up");
    app->add_option("--camera-pitch-delta", pitch, "Camera viewpoint moved: degrees down");
    app->add_option("--camera-yaw-delta", yaw, "Camera viewpoint moved: degrees left");
    app->add_option("--curvature-bias", curvature,
                    "Actuation damage: extra yaw rate per m/s (1/m, + pulls left)");
    app->add_option("--drop-prob", drop, "Each frame is dropped with this probability, in [0, 1)");
    app->add_option("--image-noise", noise, "Gaussian image noise, std dev in 8-bit levels");
    app->add_option("--blur", blur, "Gaussian blur, sigma in pixels");
    app->add_option("--exposure", exposure, "Exposure change in stops (+1 twice as bright)");
  }
  sim::Degradations get() const {
    sim::Degradations d = file.empty() ? sim::Degradations{} : sim::Degradations::fromFile(file);
    if (steer_scale) d.steer_scale = *steer_scale;
    if (height) d.camera_height_delta = *height;
    if (pitch) d.camera_pitch_delta_deg = *pitch;
    if (yaw) d.camera_yaw_delta_deg = *yaw;
    if (curvature) d.curvature_bias = *curvature;
    if (drop) d.drop_probability = *drop;
    if (noise) d.image_noise = *noise;
    if (blur) d.blur_sigma = *blur;
    if (exposure) d.exposure = *exposure;
    d.validate("degradations");
    return d;
  }
};

// Checks that a pose is a place the robot can be: inside the world and clear of obstacles.
void checkPlace(const World& world, const RobotConfig& robot, const Pose2& p,
                const std::string& flag) {
  const sim::WorldBounds b = world.bounds();
  if (!world.insideXY(p.x(), p.y()))
    throw InputError(flag + " " + poseText(p) + " is outside world '" + world.name() + "' (x in [" +
                     fmt(b.min_x) + ", " + fmt(b.max_x) + "], y in [" + fmt(b.min_y) + ", " +
                     fmt(b.max_y) + "])");
  const sim::OccupancyMap map(world, sim::bodyBand(robot));
  const double c = map.clearance(p.x(), p.y());
  if (c < robot.geometry.radius)
    throw InputError(flag + " " + poseText(p) + " is inside an obstacle of world '" + world.name() +
                     "': robot '" + robot.name + "' (radius " + fmt(robot.geometry.radius) +
                     " m) has " + fmt(c) +
                     " m of clearance there (`gnm sim world info` gives a free start pose)");
}

std::string sizeText(std::uintmax_t bytes) {
  if (bytes < 10 * 1024) return std::to_string(bytes) + " B";
  if (bytes < 10 * 1024 * 1024) return fmt(bytes / 1024.0, 4) + " kB";
  return fmt(bytes / (1024.0 * 1024.0), 3) + " MB";
}

void worldJson(JsonWriter& j, const World& w, const std::optional<Pose2>& start, double radius) {
  const sim::WorldBounds b = w.bounds();
  j.field("name", w.name()).field("resolution", w.resolution());
  j.key("bounds")
      .beginObject()
      .field("min_x", b.min_x)
      .field("min_y", b.min_y)
      .field("max_x", b.max_x);
  j.field("max_y", b.max_y).field("max_z", b.max_z).endObject();
  j.field("voxels", static_cast<long long>(w.fileVoxelCount()));
  j.field("solid_voxels", static_cast<long long>(w.solidVoxelCount()));
  j.field("ground_cells", static_cast<long long>(w.groundCellCount()));
  j.field("memory_bytes", static_cast<long long>(w.solid().memoryBytes()));
  j.field("start_radius", radius);
  if (start)
    j.key("free_start").numbers({start->x(), start->y(), start->yaw()});
  else
    j.key("free_start").null();
}

// ---------------------------------------------------------------------------------------------

void addGenerate(CLI::App* world_cmd, CommandContext& ctx) {
  struct Opts {
    std::string style, out, size;
    std::uint64_t seed = 1;
    double resolution = 0.05;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* c = world_cmd->add_subcommand(
      "generate", "Make a procedural world (deterministic from its seed) as a .ot file");
  std::string styles;
  for (const auto& s : sim::worldStyleNames()) styles += (styles.empty() ? "" : " | ") + s;
  c->add_option("--style", o->style, "World style: " + styles)->required();
  c->add_option("--seed", o->seed, "Seed: the same seed gives the same world");
  c->add_option("--size", o->size, "Width x depth in metres, e.g. 20x15 (default per style)");
  c->add_option("--resolution", o->resolution, "Voxel size in metres (default 0.05)");
  c->add_option("--out", o->out, "Output world file (.ot keeps colours; .bt occupancy only)")
      ->required();
  addJsonFlag(c, o->json);
  c->callback([&ctx, o] {
    ctx.run = [&ctx, o] {
      sim::GeneratorOptions g;
      g.style = sim::parseWorldStyle(o->style);
      g.seed = o->seed;
      g.resolution = o->resolution;
      if (!o->size.empty()) {
        const auto x = o->size.find('x');
        std::vector<double> v;
        if (x != std::string::npos)
          v = app::parseNumbersFlag(o->size.substr(0, x) + "," + o->size.substr(x + 1), 2, "--size",
                                    "WIDTHxDEPTH in metres (e.g. 20x15)");
        else
          throw InputError("--size '" + o->size + "': expected WIDTHxDEPTH in metres (e.g. 20x15)");
        g.width = v[0];
        g.depth = v[1];
      }
      const auto t0 = std::chrono::steady_clock::now();
      const World w = sim::generateWorld(g);
      w.save(o->out);
      const double secs =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const sim::OccupancyMap map(w, sim::BodyBand{});
      const auto start = map.freeStartPose(kDefaultInfoRadius);
      const auto bytes = std::filesystem::file_size(o->out);
      if (o->json) {
        JsonWriter j;
        j.beginObject().field("file", o->out).field("style", g.style);
        j.field("seed", static_cast<long long>(o->seed))
            .field("bytes", static_cast<long long>(bytes));
        worldJson(j, w, start, kDefaultInfoRadius);
        j.field("seconds", secs).endObject();
        ctx.out << j.str() << "\n";
        return 0;
      }
      const sim::WorldBounds b = w.bounds();
      ctx.out << "wrote " << o->out << ": " << g.style << " world, seed " << o->seed << ", "
              << fmt(b.width()) << " x " << fmt(b.depth()) << " x " << fmt(b.max_z) << " m at "
              << fmt(w.resolution() * 100) << " cm, " << w.fileVoxelCount() << " voxels, "
              << sizeText(bytes) << "\n";
      if (start) ctx.out << "free start pose " << poseText(*start) << "\n";
      return 0;
    };
  });
}

void addInfo(CLI::App* world_cmd, CommandContext& ctx) {
  struct Opts {
    std::string world, robot;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* c = world_cmd->add_subcommand(
      "info", "Bounds, resolution, voxel count and a free start pose of a world");
  addWorldOption(c, o->world);
  c->add_option("--robot", o->robot,
                "Robot whose radius and height the free start pose is for (default: a 0.3 m disc)");
  addJsonFlag(c, o->json);
  c->callback([&ctx, o] {
    ctx.run = [&ctx, o] {
      const World w = World::load(o->world);
      sim::BodyBand band;
      double radius = kDefaultInfoRadius;
      if (!o->robot.empty()) {
        const RobotConfig r = RobotCatalog().load(o->robot);
        band = sim::bodyBand(r);
        radius = r.geometry.radius;
      }
      const sim::OccupancyMap map(w, band);
      const auto start = map.freeStartPose(radius);
      if (o->json) {
        JsonWriter j;
        j.beginObject().field("file", o->world);
        worldJson(j, w, start, radius);
        j.endObject();
        ctx.out << j.str() << "\n";
        return 0;
      }
      const sim::WorldBounds b = w.bounds();
      ctx.out << w.name() << "\n"
              << "  bounds        x [" << fmt(b.min_x) << ", " << fmt(b.max_x) << "]  y ["
              << fmt(b.min_y) << ", " << fmt(b.max_y) << "]  z [0, " << fmt(b.max_z) << "] m\n"
              << "  resolution    " << w.resolution() << " m\n"
              << "  voxels        " << w.fileVoxelCount() << " (" << w.solidVoxelCount()
              << " above the ground, " << w.groundCellCount() << " ground columns)\n"
              << "  memory        " << sizeText(w.solid().memoryBytes()) << " as a brick grid\n";
      if (start)
        ctx.out << "  free start    " << poseText(*start) << "  (x, y, yaw; radius " << radius
                << " m)\n";
      else
        ctx.out << "  free start    none for a radius of " << radius << " m\n";
      return 0;
    };
  });
}

void addRender(CLI::App* world_cmd, CommandContext& ctx) {
  struct Opts {
    std::string world, robot, pose, out;
    int threads = 2, supersample = 1;
    std::uint64_t seed = 1;
    DegradationFlags deg;
  };
  auto o = std::make_shared<Opts>();
  auto* c = world_cmd->add_subcommand("render", "The robot's camera image at a pose, as a PNG");
  addWorldOption(c, o->world);
  c->add_option("--robot", o->robot, "Robot name or YAML file (its camera is rendered)")
      ->required();
  c->add_option("--pose", o->pose, "Base pose x,y,yaw (metres, radians) in the world")->required();
  c->add_option("--out", o->out, "Output image (.png)")->required();
  c->add_option("--threads", o->threads, "Render threads (default 2)");
  c->add_option("--supersample", o->supersample, "Rays per pixel side, 1 to 4 (default 1)");
  c->add_option("--seed", o->seed, "Seed for image noise");
  o->deg.add(c);
  c->callback([&ctx, o] {
    ctx.run = [&ctx, o] {
      const RobotConfig robot = RobotCatalog().load(o->robot);
      const Pose2 pose = app::parsePoseFlag(o->pose, "--pose");
      const sim::Degradations d = o->deg.get();
      const std::string where = robot.file.empty() ? robot.name : robot.file;
      sim::Renderer::checkSupported(d.apply(robot.camera), where);
      const World w = World::load(o->world);
      checkPlace(w, robot, pose, "--pose");
      sim::RenderOptions ro;
      ro.threads = o->threads;
      ro.supersample = o->supersample;
      const sim::Renderer renderer(w, d.apply(robot.camera), ro, where);
      cv::Mat img = renderer.render(pose);
      if (d.anyImage()) d.applyToImage(img, o->seed);
      app::writeImageFile(o->out, img);
      ctx.out << "wrote " << o->out << ": " << img.cols << "x" << img.rows << " "
              << toString(robot.camera.model) << " " << robot.camera.fov_deg << " deg from "
              << poseText(pose) << (d.any() ? ", degradations: " + d.describe() : "") << "\n";
      return 0;
    };
  });
}

void addView(CLI::App* world_cmd, CommandContext& ctx) {
  struct Opts {
    std::string world, trajectory, out, pose, robot;
    double cut = 2.0, scale = 0;
  };
  auto o = std::make_shared<Opts>();
  auto* c = world_cmd->add_subcommand(
      "view", "A top-down picture of a world (a floor plan), optionally with a trajectory");
  addWorldOption(c, o->world);
  c->add_option("--trajectory", o->trajectory,
                "A teleop path (.yaml) or a .csv with x,y columns to draw");
  c->add_option("--pose", o->pose, "A base pose x,y,yaw to mark");
  c->add_option("--robot", o->robot, "Robot whose radius the pose mark shows");
  c->add_option("--cut", o->cut, "Show voxels below this height (m, default 2)");
  c->add_option("--scale", o->scale, "Pixels per metre (default one per voxel)");
  c->add_option("--out", o->out, "Output image (.png)")->required();
  c->callback([&ctx, o] {
    ctx.run = [&ctx, o] {
      const World w = World::load(o->world);
      sim::TopView view(w, {o->cut, o->scale});
      std::size_t points = 0;
      if (!o->trajectory.empty()) {
        const auto pts = loadTrajectoryPoints(o->trajectory);
        view.drawPath(pts, cv::Scalar(40, 40, 230));
        points = pts.size();
      }
      if (!o->pose.empty()) {
        const double r =
            o->robot.empty() ? kDefaultInfoRadius : RobotCatalog().load(o->robot).geometry.radius;
        view.drawPose(app::parsePoseFlag(o->pose, "--pose"), r, cv::Scalar(230, 120, 30));
      }
      app::writeImageFile(o->out, view.image());
      ctx.out << "wrote " << o->out << ": " << view.image().cols << "x" << view.image().rows
              << " top view of " << w.name();
      if (points) ctx.out << " with " << points << " trajectory points";
      ctx.out << "\n";
      return 0;
    };
  });
}

void addRoute(CLI::App* world_cmd, CommandContext& ctx) {
  struct Opts {
    std::string world, robot, from, to, out;
    double length = 10, time = 10, spacing = 0.2, speed = 0, margin = sim::RouteRequest{}.margin;
    int iterations = 3000;
    std::uint64_t seed = 1;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* c = world_cmd->add_subcommand(
      "route",
      "A collision-free, smooth route for a robot (OMPL RRT*), written as a scripted-teleop path");
  addWorldOption(c, o->world);
  c->add_option("--robot", o->robot, "Robot name or YAML file (its radius and height)")->required();
  auto* from = c->add_option("--from", o->from, "Start x,y (metres)");
  auto* to = c->add_option("--to", o->to, "Goal x,y (metres)");
  from->needs(to);
  to->needs(from);
  c->add_option("--length", o->length,
                "Without --from/--to: a route about this long (m, default 10)")
      ->excludes(from);
  c->add_option("--seed", o->seed, "Seed for the ends (with --length) and the planner");
  c->add_option("--iterations", o->iterations, "RRT* iterations (default 3000)");
  c->add_option("--time", o->time, "Planning time cap in seconds (default 10)");
  c->add_option("--spacing", o->spacing, "Metres between waypoints (default 0.2)");
  c->add_option("--margin", o->margin, "Clearance kept beyond the robot's radius (m)")
      ->capture_default_str();
  c->add_option("--speed", o->speed,
                "Driving speed written into the path (m/s; default the robot's max_v)");
  c->add_option("--out", o->out, "Output path file (.yaml)")->required();
  addJsonFlag(c, o->json);
  c->callback([&ctx, o] {
    ctx.run = [&ctx, o] {
      const RobotConfig robot = RobotCatalog().load(o->robot);
      sim::RouteRequest req;
      if (!o->from.empty()) {
        req.from = app::parsePointFlag(o->from, "--from");
        req.to = app::parsePointFlag(o->to, "--to");
      }
      req.length = o->length;
      req.seed = o->seed;
      req.iterations = o->iterations;
      req.time_limit = o->time;
      req.spacing = o->spacing;
      if (!(o->margin >= 0)) throw InputError("--margin: expected metres >= 0");
      req.margin = o->margin;
      const World w = World::load(o->world);
      const sim::RoutePlanner planner(w, robot);
      const sim::Route route = planner.plan(req);
      TeleopPath path;
      path.world = std::filesystem::path(o->world).filename().string();
      path.robot = robot.name;
      path.start = route.start;
      if (o->speed > 0) path.speed = o->speed;
      path.waypoints = route.waypoints;
      path.save(o->out);
      if (o->json) {
        JsonWriter j;
        j.beginObject().field("file", o->out).field("world", o->world).field("robot", robot.name);
        j.key("start").numbers({route.start.x(), route.start.y(), route.start.yaw()});
        j.key("goal").numbers({route.waypoints.back().x(), route.waypoints.back().y()});
        j.field("waypoints", static_cast<long long>(route.waypoints.size()))
            .field("length", route.length);
        j.field("grid_length", route.grid_length).field("min_clearance", route.min_clearance);
        j.field("iterations", route.iterations).endObject();
        ctx.out << j.str() << "\n";
        return 0;
      }
      ctx.out << "wrote " << o->out << ": " << route.waypoints.size() << " waypoints, "
              << fmt(route.length) << " m from " << poseText(route.start) << " to ("
              << fmt(route.waypoints.back().x()) << ", " << fmt(route.waypoints.back().y())
              << "), min clearance " << fmt(route.min_clearance) << " m\n";
      return 0;
    };
  });
}

void addDrive(CLI::App* sim_cmd, CommandContext& ctx) {
  struct Opts {
    std::string world, robot, start, teleop = "keyboard", log;
    bool realtime = false;
    double duration = 0;
    std::uint64_t seed = 1;
    DegradationFlags deg;
  };
  auto o = std::make_shared<Opts>();
  auto* c = sim_cmd->add_subcommand(
      "drive", "Drive a simulated robot by keyboard, joystick or a scripted path");
  addWorldOption(c, o->world);
  c->add_option("--robot", o->robot, "Robot name or YAML file")->required();
  c->add_option("--start", o->start,
                "Start pose x,y,yaw (default: the path's start, else the world's free start)");
  c->add_option("--teleop", o->teleop,
                "keyboard | joystick[:DEVICE] | path:FILE (default keyboard)");
  c->add_flag("--realtime", o->realtime,
              "Pace simulated time to the wall clock (always on for keyboard and joystick)");
  c->add_option("--duration", o->duration,
                "Stop after this many simulated seconds (default: when the teleop ends)");
  c->add_option("--log", o->log, "Write the true and odometry poses per frame to this CSV");
  c->add_option("--seed", o->seed, "Seed for odometry drift, dropped frames and image noise");
  o->deg.add(c);
  c->callback([&ctx, o] {
    ctx.run = [&ctx, o] {
      const RobotConfig robot = RobotCatalog().load(o->robot);
      sim::SimOptions so;
      so.seed = o->seed;
      so.degradations = o->deg.get();
      sim::Renderer::checkSupported(so.degradations.apply(robot.camera),
                                    robot.file.empty() ? robot.name : robot.file);
      so.world = World::loadShared(o->world);
      const bool human = o->teleop == "keyboard" || o->teleop.rfind("joystick", 0) == 0;
      if (human || o->realtime) so.realtime = true;
      if (!o->start.empty()) {
        so.start = app::parsePoseFlag(o->start, "--start");
      } else if (o->teleop.rfind("path:", 0) == 0) {
        const TeleopPath p = TeleopPath::load(o->teleop.substr(5));
        so.start = p.start;
      }
      if (so.start) checkPlace(*so.world, robot, *so.start, "--start");
      auto robot_ptr = makeRobot(robot, &so);
      Robot& r = *robot_ptr;
      GroundTruth& truth = *groundTruthOf(r);
      std::ofstream log;
      if (!o->log.empty()) {
        log.open(o->log);
        if (!log) throw InputError("cannot write log '" + o->log + "'");
        log << "t,x,y,yaw,odom_x,odom_y,odom_yaw,v,w\n";
      }
      const app::InterruptScope interrupt;
      r.start();
      const Pose2 start_pose = truth.truePose();
      auto teleop = makeTeleop(o->teleop, r);
      const auto wall0 = std::chrono::steady_clock::now();
      const bool progress = !human && isatty(2);
      std::size_t frames = 0;
      app::TeleopDriveHooks hooks;
      hooks.no_frame_limit = 0;  // the simulator always renders
      hooks.before_frame = [&]() -> std::optional<std::string> {
        if (interrupt.requested()) return "interrupted";
        return std::nullopt;
      };
      // (The keyboard's preview shows collisions itself; a log line would scribble over it.)
      hooks.on_events = [&](const std::vector<RobotEvent>& events) {
        for (const auto& e : events)
          if (e.kind == RobotEvent::Kind::kCollision && o->teleop != "keyboard")
            spdlog::warn("t {:.2f} s: {}", e.stamp, e.message);
      };
      hooks.on_frame = [&](const Frame& frame) -> std::optional<std::string> {
        ++frames;
        if (log.is_open()) {
          const Pose2 p = truth.truePose();
          const VelocityCommand v = truth.trueVelocity();
          log << frame.stamp << "," << p.x() << "," << p.y() << "," << p.yaw() << ","
              << frame.odometry.x() << "," << frame.odometry.y() << "," << frame.odometry.yaw()
              << "," << v.v << "," << v.w << "\n";
        }
        if (o->duration > 0 && frame.stamp >= o->duration) return "the duration was reached";
        return std::nullopt;
      };
      hooks.after_command = [&](const Frame& frame) {
        if (progress && frames % 8 == 0)
          std::fprintf(stderr, "\r  t %.1f s  %.1f m  ", frame.stamp, truth.distanceTravelled());
      };
      std::string why;
      try {
        why = app::driveByTeleop(r, *teleop, hooks);
      } catch (...) {
        r.stop();
        throw;
      }
      if (auto* p = dynamic_cast<PathTeleop*>(teleop.get()); p && why == "the teleop ended")
        why = std::string("the path teleop ") + p->outcomeName();
      r.stop();
      teleop.reset();  // restores the terminal before printing
      if (progress) std::fprintf(stderr, "\r\x1b[K");
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      const Pose2 p = truth.truePose(), od = r.odometry();
      const Pose2 od_world = start_pose * od;
      ctx.out << "drove " << robot.name << " in " << so.world->name() << ": " << why << "\n"
              << "  simulated     " << fmt(truth.trueTime(), 4) << " s (" << frames
              << " frames) in " << fmt(wall, 3) << " s of wall time\n"
              << "  distance      " << fmt(truth.distanceTravelled(), 4) << " m, "
              << truth.collisionCount() << " collisions\n"
              << "  true pose     " << poseText(p) << "\n"
              << "  odometry      " << poseText(od) << " (drift " << fmt(od_world.distanceTo(p))
              << " m)\n";
      if (!o->log.empty()) ctx.out << "  log           " << o->log << "\n";
      return 0;
    };
  });
}

}  // namespace

void registerSimCommands(CLI::App& app, CommandContext& ctx) {
  auto* sim = addCommandGroup(app, "sim", "The simulator: worlds, rendering, routes, driving");
  auto* world =
      sim->add_subcommand("world", "Generate, inspect, render and plan in simulator worlds");
  world->require_subcommand(1);
  addGenerate(world, ctx);
  addInfo(world, ctx);
  addRender(world, ctx);
  addView(world, ctx);
  addRoute(world, ctx);
  addDrive(sim, ctx);
}

}  // namespace gnm::cli
