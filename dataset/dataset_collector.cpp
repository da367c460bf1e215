#include "dataset/dataset_collector.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <set>

#include "core/errors.h"
#include "dataset/numpy_pickle.h"
#include "dataset/perturbed_states.h"
#include "robots/sim/renderer.h"
#include "robots/sim/route_planner.h"
#include "robots/sim/sim_robot.h"
#include "robots/sim/world.h"
#include "robots/sim/world_generator.h"
#include "robots/teleop/path_teleop.h"
#include "robots/teleop/teleop_path.h"

namespace fs = std::filesystem;

namespace gnm {
namespace {

constexpr const char* kSidecar = "gnm_traj.yaml";  // per trajectory: frames and path length
constexpr const char* kViewFolder = "view";
constexpr double kMinMountHeight = 0.05;  // m: a drawn mount never goes below this
constexpr int kLegsPerExploration = 3;
constexpr int kEndpointTries = 40;
constexpr double kDropBeforeCollision_s = 1.5;
constexpr double kWideMargin = 0.2;     // m beyond the radius that routes keep when they can
constexpr double kNarrowMargin = 0.05;  // and when they cannot
constexpr double kMaxLookahead = 1.2;   // m: longer ones cut corners into door frames
constexpr double kSlowClearance =
    0.6;  // m of free space beyond the radius below which the operator slows
constexpr double kMinSpeedFraction = 0.35;
constexpr double kQuietClearance =
    0.25;  // m of free space beyond the radius below which the wander fades

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t x = a ^ (b + 0x9e3779b97f4a7c15ULL + (a << 6) + (a >> 2));
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  return x;
}

std::uint64_t hashString(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  return h;
}

struct Job {
  std::string world;  // file
  std::string world_name;
  const RobotConfig* robot;
  int index;
  bool test;
  std::string name;
  std::uint64_t seed;  // the drive's (a recovery branch replans its drive's route from it)
  int branch = -1;     // -1: the drive itself; j >= 0: its recovery branch j
};

struct TrajectoryResult {
  int frames = 0;
  double length = 0;                 // metres between consecutive samples, summed
  std::string ended = "no route";    // why the drive ended
  CameraConfig camera, view_camera;  // the mounts the frames (and view/) were rendered from
  std::string perturbation;          // recovery branches: the state it started in
};

// Appended to a robot's name: the dataset of its branches (drawn perturbations, or a learner's).
constexpr const char* kRecoveryName = "_recovery";
constexpr const char* kDaggerName = "_dagger";

bool jittersMount(const CollectOptions& o) {
  return o.mount_height_jitter > 0 || o.mount_pitch_jitter_deg > 0 || o.mount_yaw_jitter_deg > 0;
}

// A mount drawn around the configured one; a third of the draws keep it as it is.
CameraConfig drawMount(const CameraConfig& nominal, const CollectOptions& o, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0), sym(-1.0, 1.0);
  CameraConfig c = nominal;
  if (!jittersMount(o) || unit(rng) < 1.0 / 3.0) return c;
  c.mount_height = std::max(kMinMountHeight, c.mount_height + o.mount_height_jitter * sym(rng));
  c.pitch_deg += o.mount_pitch_jitter_deg * sym(rng);
  c.yaw_deg += o.mount_yaw_jitter_deg * sym(rng);
  return c;
}

// A random free point at least `radius` from obstacles, or nullopt.
std::optional<Eigen::Vector2d> randomFreePoint(const sim::OccupancyMap& map, double radius,
                                               std::mt19937_64& rng, const sim::WorldBounds& b) {
  std::uniform_real_distribution<double> ux(b.min_x, b.max_x), uy(b.min_y, b.max_y);
  for (int i = 0; i < 2000; ++i) {
    const double x = ux(rng), y = uy(rng);
    if (map.discFree(x, y, radius)) return Eigen::Vector2d(x, y);
  }
  return std::nullopt;
}

// The route a scripted operator drives: one goal-directed leg, or an exploration of several
// legs between random places (sharper turns where the legs meet).
std::optional<sim::Route> planRoute(const sim::RoutePlanner& planner, const sim::World& world,
                                    const RobotConfig& robot, const CollectOptions& o,
                                    std::mt19937_64& rng, bool explore, double attempt_margin) {
  // Routes keep a wide berth where the world allows (a tracker cuts corners by more than a few
  // centimetres), a narrow one where it must (doors).
  const double margin = attempt_margin;
  const double radius = robot.geometry.radius + margin + 0.05;
  if (!explore) {
    for (int attempt = 0; attempt < 4; ++attempt) {
      sim::RouteRequest req;
      req.length = o.route_length;
      req.seed = rng();
      req.margin = margin;
      try {
        return planner.plan(req);
      } catch (const std::exception&) {
      }
    }
    return std::nullopt;
  }
  const auto bounds = world.bounds();
  std::optional<Eigen::Vector2d> from = randomFreePoint(planner.map(), radius, rng, bounds);
  if (!from) return std::nullopt;
  sim::Route all;
  const double leg = o.route_length / kLegsPerExploration;
  for (int l = 0; l < kLegsPerExploration; ++l) {
    bool ok = false;
    for (int t = 0; t < kEndpointTries && !ok; ++t) {
      auto to = randomFreePoint(planner.map(), radius, rng, bounds);
      if (!to || (*to - *from).norm() < 0.5 * leg || (*to - *from).norm() > 2.0 * leg) continue;
      sim::RouteRequest req;
      req.from = *from;
      req.to = *to;
      req.seed = rng();
      req.margin = margin;
      try {
        const sim::Route r = planner.plan(req);
        if (all.waypoints.empty()) {
          all = r;
        } else {
          all.waypoints.insert(all.waypoints.end(), r.waypoints.begin() + 1, r.waypoints.end());
          all.length += r.length;
        }
        from = *to;
        ok = true;
      } catch (const std::exception&) {
      }
    }
    if (!ok) break;
  }
  if (all.waypoints.size() < 2) return std::nullopt;
  return all;
}

// The learner's drive of each route that has branches left to make, driven once (by the first
// branch that needs it) and kept for the drive's other branches.
using LearnerDrives = std::map<std::string, LearnerDrive>;

TrajectoryResult drive(const Job& job, const std::shared_ptr<const sim::World>& world,
                       const sim::RoutePlanner& planner, const CollectOptions& o,
                       const fs::path& dir, LearnerDrives& learner_drives) {
  std::mt19937_64 rng(job.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // Mounts come from their own stream, so that turning the jitter on leaves the routes as they
  // were for the same seed.
  std::mt19937_64 mount_rng(mix(job.seed, 0x6d6f756e74ULL));
  RobotConfig robot = *job.robot;
  robot.camera = drawMount(job.robot->camera, o, mount_rng);
  const CameraConfig view_camera = drawMount(job.robot->camera, o, mount_rng);
  const bool explore = unit(rng) < o.exploration_fraction;
  auto route = planRoute(planner, *world, robot, o, rng, explore, kWideMargin);
  if (!route) route = planRoute(planner, *world, robot, o, rng, explore, kNarrowMargin);
  if (!route) return {};

  TeleopPath path;
  path.world = job.world_name;
  path.robot = robot.name;
  path.waypoints = route->waypoints;
  const double speed = robot.max_v * (0.6 + 0.4 * unit(rng));
  path.speed = speed;
  // Short lookaheads track tightly (sharp turns); long ones cut corners smoothly.
  path.lookahead = std::clamp(speed * (1.0 + 2.0 * unit(rng)), 0.3, kMaxLookahead);
  if (robot.drive == DriveType::kAckermann)
    path.lookahead = std::max(path.lookahead, robot.geometry.wheelbase * 1.5);

  sim::SimOptions sim_options;
  sim_options.world = world;
  Eigen::Vector2d d = route->waypoints[1] - route->waypoints[0];
  sim_options.start =
      Pose2(route->waypoints[0].x(), route->waypoints[0].y(), std::atan2(d.y(), d.x()));
  sim_options.seed = job.seed;
  double max_seconds = o.max_seconds;
  std::optional<BranchStart> recovery;
  if (job.branch >= 0) {
    const RouteCurve curve(route->waypoints);
    TrajectoryResult none;
    if (o.learner) {
      const std::string drive_name = job.name.substr(0, job.name.rfind('_'));
      auto it = learner_drives.find(drive_name);
      if (it == learner_drives.end()) {
        LearnerDriveOptions lo = o.learner_drive;
        lo.seed = mix(job.seed, 0x6c6561726eULL);
        it = learner_drives
                 .emplace(drive_name, driveLearner(*o.learner, world, planner.map(), robot, curve,
                                                   speed, o.recovery, lo))
                 .first;
      }
      if (job.branch < static_cast<int>(it->second.starts.size()))
        recovery = it->second.starts[job.branch];
      none.ended = "learner reached no more states";
    } else {
      // The branch's own stream, so that the drive and each branch stay as they are when the
      // number of branches changes.
      std::mt19937_64 branch_rng(mix(job.seed, 0x7265636fULL + job.branch));
      recovery = drawRecoveryStart(curve, speed / robot.frame_rate, job.branch, o.recovery,
                                   planner.map(), robot.geometry.radius, branch_rng);
      none.ended = "no free perturbed state";
    }
    if (!recovery) return none;
    auto back = expertPath(*recovery, curve, planner, robot.geometry.radius,
                           mix(job.seed, 0x6261636bULL + job.branch));
    if (!back) {
      none.ended = "no way back to the route";
      return none;
    }
    path.waypoints = std::move(*back);
    sim_options.start = recovery->state;
    sim_options.seed = mix(job.seed, job.branch);
    max_seconds = o.recovery_seconds;
  }
  sim_options.realtime = false;
  sim_options.render.threads = 2;
  sim::SimRobot sim(robot, sim_options);
  std::unique_ptr<sim::Renderer> view;
  cv::Mat view_image;
  if (o.second_view) {
    view = std::make_unique<sim::Renderer>(*world, view_camera, sim_options.render, robot.name);
    fs::create_directories(dir / kViewFolder);
  }
  sim.start();
  PathTeleop teleop(path, robot, [&sim] { return sim.truePose(); });
  // The expert of a recovery branch does not wander: its labels are the way back.
  const double noise_level = recovery ? 0.0 : o.steer_noise * unit(rng) * robot.max_w;
  std::normal_distribution<double> gauss(0.0, 1.0);
  double swerve = 0.0;  // the Ornstein-Uhlenbeck state, rad/s
  const double step_s = 1.0 / robot.frame_rate;
  const double keep = std::exp(-step_s / std::max(1e-3, o.steer_noise_tau));

  std::vector<double> xy, yaw;
  const std::vector<int> jpeg = {cv::IMWRITE_JPEG_QUALITY, o.jpeg_quality};
  TrajectoryResult result;
  result.ended = "time limit";
  result.camera = robot.camera;
  result.view_camera = view_camera;
  Pose2 last;
  auto keep_pose = [&](const Pose2& pose) {
    xy.push_back(pose.x());
    xy.push_back(pose.y());
    yaw.push_back(pose.yaw());
    if (result.frames > 0) result.length += last.distanceTo(pose);
    last = pose;
    ++result.frames;
  };
  auto write_frame = [&](const fs::path& folder, const cv::Mat& image) {
    if (!cv::imwrite((folder / (std::to_string(result.frames) + ".jpg")).string(), image, jpeg))
      throw std::runtime_error("cannot write frames under " + folder.string());
  };
  if (recovery) {
    // The context that led to the state, rendered from the drive's own mounts.
    result.perturbation = recovery->origin;
    sim::Renderer lead_in(*world, robot.camera, sim_options.render, robot.name);
    for (const Pose2& pose : recovery->lead_in) {
      write_frame(dir, lead_in.render(pose));
      if (view) {
        view->render(pose, view_image);
        write_frame(dir / kViewFolder, view_image);
      }
      keep_pose(pose);
    }
  }
  while (sim.trueTime() <= max_seconds) {
    const auto frame = sim.nextFrame(1.0);
    if (!frame) {  // (dropped frames are off in data collection)
      result.ended = "no frame";
      break;
    }
    bool collided = false;
    for (const auto& e : sim.pollEvents()) collided |= e.kind == RobotEvent::Kind::kCollision;
    if (collided) {
      // The last moments before a crash teach driving into things: drop them.
      const int drop =
          std::min<int>(result.frames, int(std::ceil(kDropBeforeCollision_s * robot.frame_rate)));
      for (int i = result.frames - drop; i < result.frames; ++i) {
        fs::remove(dir / (std::to_string(i) + ".jpg"));
        fs::remove(dir / kViewFolder / (std::to_string(i) + ".jpg"));
      }
      result.frames -= drop;
      xy.resize(2 * std::size_t(result.frames));
      yaw.resize(std::size_t(result.frames));
      result.length = 0;
      for (int i = 1; i < result.frames; ++i)
        result.length += std::hypot(xy[2 * i] - xy[2 * i - 2], xy[2 * i + 1] - xy[2 * i - 1]);
      result.ended = "collision";
      break;
    }
    const Pose2 pose = sim.truePose();
    write_frame(dir, frame->image);
    if (view) {
      view->render(pose, view_image);
      write_frame(dir / kViewFolder, view_image);
    }
    keep_pose(pose);
    auto cmd = teleop.next(*frame);
    if (!cmd) {
      result.ended = teleop.outcomeName();
      break;
    }
    // Like a careful operator, slow down where it is tight: v and w scale together, so the arc
    // stays the one the tracker chose while the base's lag and acceleration limits matter less.
    const double room = planner.map().clearance(pose.x(), pose.y()) - robot.geometry.radius;
    const double slow = std::clamp(room / kSlowClearance, kMinSpeedFraction, 1.0);
    cmd->v *= slow;
    cmd->vy *= slow;
    cmd->w *= slow;
    if (noise_level > 0) {
      swerve = keep * swerve + noise_level * std::sqrt(1.0 - keep * keep) * gauss(rng);
      // The operator sees the world: wander in the open, track tightly near obstacles (doors),
      // so that the drifts rarely end in a crash.
      const double damp = std::clamp((room - kQuietClearance) / kQuietClearance, 0.0, 1.0);
      cmd->w = std::clamp(cmd->w + damp * swerve, -robot.max_w, robot.max_w);
    }
    sim.command(*cmd);
  }
  sim.stop();
  writeNumpyPickle((dir / "traj_data.pkl").string(),
                   {{"position", {{static_cast<size_t>(result.frames), 2}, xy}},
                    {"yaw", {{static_cast<size_t>(result.frames)}, yaw}}});
  return result;
}

void writeLines(const fs::path& file, const std::vector<std::string>& lines) {
  fs::create_directories(file.parent_path());
  std::ofstream out(file);
  for (const auto& l : lines) out << l << "\n";
}

}  // namespace

DatasetCollector::DatasetCollector(CollectOptions options) : options_(std::move(options)) {}

void DatasetCollector::validate() {
  if (options_.out.empty()) throw InputError("--out: give a folder for the dataset");
  if (options_.robots.empty()) throw InputError("--robots: give at least one robot");
  if (options_.world_files.empty() && options_.generate <= 0)
    throw InputError("give --worlds W.ot ... or --generate N (or both)");
  if (options_.trajectories < 1) throw InputError("--trajectories must be at least 1");
  if (options_.recovery < 0 || options_.recovery > 50)
    throw InputError("--recovery: expected 0 to 50 branches per drive, got " +
                     std::to_string(options_.recovery));
  if (options_.learner && options_.recovery < 1)
    throw InputError(
        "--policy: give --recovery N, the states of each drive the model's own drive "
        "hands to the expert");
  if (!(options_.recovery_seconds > 0) || !std::isfinite(options_.recovery_seconds))
    throw InputError("--recovery-seconds: expected a positive number of seconds");
  if (!(options_.recovery_weight > 0) || !std::isfinite(options_.recovery_weight))
    throw InputError("--recovery-weight: expected a positive sampling weight");
  for (char c : options_.dataset_suffix)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-')
      throw InputError("--dataset-suffix '" + options_.dataset_suffix +
                       "': use letters, digits, '_' and '-' only");
  if (!(options_.route_length > 0)) throw InputError("--length must be > 0 metres");
  if (options_.test_fraction < 0 || options_.test_fraction >= 1)
    throw InputError("--test-fraction must be in [0, 1)");
  if (options_.mount_height_jitter < 0 || options_.mount_pitch_jitter_deg < 0 ||
      options_.mount_yaw_jitter_deg < 0)
    throw InputError("--mount-jitter: give non-negative amounts (metres, degrees, degrees)");
  if (options_.mount_pitch_jitter_deg > 45 || options_.mount_yaw_jitter_deg > 45)
    throw InputError("--mount-jitter: turns of more than 45 degrees are not a mount's error");
  std::set<std::string> names;
  for (const auto& r : options_.robots) {
    sim::Renderer::checkSupported(r.camera, r.file.empty() ? r.name : r.file);
    if (!names.insert(r.name).second)
      throw InputError("robot '" + r.name + "' is given twice; each robot is one dataset");
  }
  for (const auto& s : options_.styles) sim::parseWorldStyle(s);
  for (const auto& w : options_.world_files) sim::World::load(w);  // InputError names the file
}

CollectSummary DatasetCollector::run(const std::function<void(const CollectProgress&)>& progress) {
  validate();
  const fs::path out = options_.out;
  fs::create_directories(out);
  worlds_ = options_.world_files;
  std::vector<std::string> styles =
      options_.styles.empty() ? sim::worldStyleNames() : options_.styles;
  for (int i = 0; i < options_.generate; ++i) {
    const std::string style = styles[i % styles.size()];
    char name[64];
    std::snprintf(name, sizeof name, "world_%03d_%s.ot", i, style.c_str());
    const fs::path file = out / "worlds" / name;
    if (!fs::exists(file)) {
      fs::create_directories(file.parent_path());
      sim::GeneratorOptions g;
      g.style = sim::parseWorldStyle(style);
      g.seed = mix(options_.seed, 1000 + i);
      if (options_.world_size > 0) g.width = g.depth = options_.world_size;
      const fs::path tmp = file.string() + ".partial.ot";
      sim::generateWorld(g).save(tmp.string());
      fs::rename(tmp, file);
    }
    worlds_.push_back(file.string());
  }
  // The last worlds of the list are held out (generated worlds cycle through the styles, so the
  // test worlds cover several styles).
  const int n_test =
      options_.test_fraction > 0
          ? std::max(1, static_cast<int>(std::lround(worlds_.size() * options_.test_fraction)))
          : 0;
  if (n_test >= static_cast<int>(worlds_.size()) && options_.test_fraction > 0)
    throw InputError(
        "holding out " + std::to_string(n_test) + " of " + std::to_string(worlds_.size()) +
        " worlds leaves none to train on: give more worlds or a smaller --test-fraction");
  CollectSummary summary;
  std::vector<Job> jobs;
  for (size_t w = 0; w < worlds_.size(); ++w) {
    const bool test = static_cast<int>(w) >= static_cast<int>(worlds_.size()) - n_test;
    const std::string world_name = fs::path(worlds_[w]).stem().string();
    (test ? summary.test_worlds : summary.train_worlds).push_back(world_name);
    for (const auto& robot : options_.robots)
      for (int k = 0; k < options_.trajectories; ++k) {
        char name[256];
        std::snprintf(name, sizeof name, "%s_%s_%03d", world_name.c_str(), robot.name.c_str(), k);
        const std::uint64_t seed =
            mix(mix(options_.seed, hashString(world_name)), mix(hashString(robot.name), k));
        jobs.push_back({worlds_[w], world_name, &robot, k, test, name, seed});
        for (int j = 0; j < options_.recovery; ++j)
          jobs.push_back({worlds_[w], world_name, &robot, k, test,
                          std::string(name) + (options_.learner ? "_d" : "_r") + std::to_string(j),
                          seed, j});
      }
  }

  // Per robot: its drives, and its recovery branches (a dataset of their own, so that training
  // can weigh them apart).
  struct Split {
    std::vector<std::string> train, test;
    long long frames = 0;
  };
  struct Tally {
    Split drives, branches;
    double length = 0;  // of the drives: the operator's pace
    long long steps = 0;
  };
  std::map<std::string, Tally> tally;
  CollectProgress p;
  p.total = static_cast<int>(jobs.size());
  std::shared_ptr<const sim::World> world;
  std::string world_file;
  std::map<std::string, std::unique_ptr<sim::RoutePlanner>> planners;  // per robot, this world
  LearnerDrives learner_drives;
  for (const Job& job : jobs) {
    const fs::path dir = out / job.robot->name / job.name;
    p.current = job.name;
    TrajectoryResult result;
    bool have = false;
    if (fs::exists(dir / kSidecar)) {  // finished by an earlier run
      const YAML::Node s = YAML::LoadFile((dir / kSidecar).string());
      result.frames = s["frames"].as<int>();
      result.length = s["length"].as<double>();
      have = true;
      ++p.skipped;
      ++summary.resumed;
    } else {
      if (world_file != job.world) {
        world = sim::World::loadShared(job.world);
        world_file = job.world;
        planners.clear();
        learner_drives.clear();
      }
      auto& planner = planners[job.robot->name];
      if (!planner) planner = std::make_unique<sim::RoutePlanner>(*world, *job.robot);
      const fs::path tmp = dir.string() + ".partial";
      fs::remove_all(tmp);
      fs::create_directories(tmp);
      result = drive(job, world, *planner, options_, tmp, learner_drives);
      if (result.frames >= options_.min_frames) {
        YAML::Emitter e;
        e << YAML::BeginMap << YAML::Key << "frames" << YAML::Value << result.frames << YAML::Key
          << "length" << YAML::Value << result.length << YAML::Key << "world" << YAML::Value
          << job.world_name << YAML::Key << "robot" << YAML::Value << job.robot->name << YAML::Key
          << "seed" << YAML::Value << job.seed << YAML::Key << "ended" << YAML::Value
          << result.ended;
        if (job.branch >= 0)
          e << YAML::Key << "recovery_branch" << YAML::Value << job.branch << YAML::Key
            << "perturbation" << YAML::Value << result.perturbation;
        if (jittersMount(options_) || options_.second_view) {
          auto mount = [&e](const char* key, const CameraConfig& c) {
            e << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
              << "mount_height" << YAML::Value << c.mount_height << YAML::Key << "pitch_deg"
              << YAML::Value << c.pitch_deg << YAML::Key << "yaw_deg" << YAML::Value << c.yaw_deg
              << YAML::EndMap;
          };
          mount("camera", result.camera);
          if (options_.second_view) mount("view_camera", result.view_camera);
        }
        e << YAML::EndMap;
        std::ofstream(tmp / kSidecar) << e.c_str() << "\n";
        fs::remove_all(dir);
        fs::rename(tmp, dir);
        have = true;
      } else {
        fs::remove_all(tmp);
        ++p.dropped;
        ++summary.dropped;
        ++summary.dropped_because[result.ended];
      }
    }
    if (have) {
      Tally& t = tally[job.robot->name];
      Split& split = job.branch < 0 ? t.drives : t.branches;
      (job.test ? split.test : split.train).push_back(job.name);
      split.frames += result.frames;
      if (job.branch < 0) {
        t.length += result.length;
        t.steps += result.frames - 1;
      } else {
        ++summary.recovery;
      }
      p.frames += result.frames;
      ++summary.trajectories;
    }
    ++p.done;
    if (progress) progress(p);
  }

  YAML::Emitter cfg;
  cfg << YAML::Comment("written by gnm dataset collect: one dataset per robot, authors' format");
  cfg << YAML::BeginMap << YAML::Key << "datasets" << YAML::Value << YAML::BeginMap;
  for (const auto& robot : options_.robots) {
    const Tally& t = tally[robot.name];
    if (t.drives.train.empty() && t.drives.test.empty()) {
      summary.empty_datasets.push_back(robot.name);  // no usable drive: not a dataset
      continue;
    }
    // The branches' sample spacing is their drives' (the operator's pace): their turns in place
    // and restarts would shrink it and so stretch their normalised labels against the drives'.
    const double spacing = t.steps > 0 ? t.length / t.steps : 0.0;
    for (const bool branches : {false, true}) {
      const Split& split = branches ? t.branches : t.drives;
      if (split.train.empty() && split.test.empty()) continue;
      CollectSummary::Dataset d;
      d.name = robot.name + (branches ? (options_.learner ? kDaggerName : kRecoveryName) : "") +
               options_.dataset_suffix;
      d.train = static_cast<int>(split.train.size());
      d.test = static_cast<int>(split.test.size());
      d.frames = split.frames;
      d.metric_waypoint_spacing = spacing;
      summary.datasets.push_back(d);
      writeLines(out / "splits" / d.name / "train" / "traj_names.txt", split.train);
      writeLines(out / "splits" / d.name / "test" / "traj_names.txt", split.test);
      cfg << YAML::Key << d.name << YAML::Value << YAML::BeginMap;
      // Relative to this file, so that the dataset folder can be moved or named relatively.
      cfg << YAML::Key << "data_folder" << YAML::Value << robot.name;
      cfg << YAML::Key << "split_folder" << YAML::Value << "splits/" + d.name;
      cfg << YAML::Key << "metric_waypoint_spacing" << YAML::Value << d.metric_waypoint_spacing;
      if (branches && options_.recovery_weight != 1.0)
        cfg << YAML::Key << "weight" << YAML::Value << options_.recovery_weight;
      cfg << YAML::Key << "frame_rate" << YAML::Value << robot.frame_rate;
      cfg << YAML::Key << "robot" << YAML::Value << (robot.file.empty() ? robot.name : robot.file);
      cfg << YAML::Key << "drive" << YAML::Value << toString(robot.drive);
      cfg << YAML::Key << "max_v" << YAML::Value << robot.max_v;
      cfg << YAML::Key << "camera" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
          << "model" << YAML::Value << toString(robot.camera.model) << YAML::Key << "fov_deg"
          << YAML::Value << robot.camera.fov_deg << YAML::Key << "mount_height" << YAML::Value
          << robot.camera.mount_height << YAML::Key << "width" << YAML::Value << robot.camera.width
          << YAML::Key << "height" << YAML::Value << robot.camera.height << YAML::EndMap;
      cfg << YAML::Key << "trajectories" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
          << "train" << YAML::Value << d.train << YAML::Key << "test" << YAML::Value << d.test
          << YAML::EndMap;
      cfg << YAML::Key << "frames" << YAML::Value << d.frames << YAML::EndMap;
    }
  }
  cfg << YAML::EndMap;
  cfg << YAML::Key << "train_worlds" << YAML::Value << YAML::Flow << summary.train_worlds;
  cfg << YAML::Key << "test_worlds" << YAML::Value << YAML::Flow << summary.test_worlds;
  cfg << YAML::Key << "seed" << YAML::Value << options_.seed;
  if (jittersMount(options_))
    cfg << YAML::Key << "mount_jitter" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
        << "height" << YAML::Value << options_.mount_height_jitter << YAML::Key << "pitch_deg"
        << YAML::Value << options_.mount_pitch_jitter_deg << YAML::Key << "yaw_deg" << YAML::Value
        << options_.mount_yaw_jitter_deg << YAML::EndMap;
  if (options_.second_view) cfg << YAML::Key << "second_view" << YAML::Value << kViewFolder;
  if (options_.recovery > 0)
    cfg << YAML::Key << "recovery_branches" << YAML::Value << options_.recovery;
  cfg << YAML::EndMap;
  std::ofstream(out / "data_config.yaml") << cfg.c_str() << "\n";
  summary.frames = p.frames;
  return summary;
}

}  // namespace gnm
