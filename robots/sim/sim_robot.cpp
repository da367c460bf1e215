#include "robots/sim/sim_robot.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/errors.h"

namespace gnm::sim {
namespace {

std::shared_ptr<const World> worldOf(const SimOptions& o) {
  if (o.world) return o.world;
  if (o.world_path.empty()) throw InputError("the simulator needs a world (a .ot or .bt file)");
  return World::loadShared(o.world_path);
}

bool realtimeFrom(const RobotConfig& c, const SimOptions& o) {
  if (o.realtime) return *o.realtime;
  if (c.driver.type == "sim" && c.driver.settings)
    return c.driver.settings->booleanOr("realtime", false);
  return false;
}

std::string where(const RobotConfig& c) { return c.file.empty() ? c.name : c.file; }

std::string fmt(double v, int precision = 3) {
  std::ostringstream os;
  os.precision(precision);
  os << v;
  return os.str();
}

}  // namespace

SimRobot::SimRobot(RobotConfig config, SimOptions options)
    : config_(std::move(config)),
      options_(std::move(options)),
      world_(worldOf(options_)),
      kin_(config_, options_.degradations),
      odom_(options_.odometry.value_or(config_.odometry), options_.seed),
      clock_([this](double t) { advanceTo(t); }),
      frame_rng_(mix64(options_.seed ^ 0xf4a3e5ULL)),
      realtime_(realtimeFrom(config_, options_)) {
  options_.degradations.validate();
  if (options_.degradations.anyWorld() && !options_.appearance_applied)
    throw InputError(
        "degradations added_objects and people change the world beside a route: place them with "
        "sim::changeAppearance() (gnm eval does) and set SimOptions::appearance_applied; the "
        "simulator alone does not know the route");
  const CameraConfig cam = options_.degradations.apply(config_.camera);
  renderer_ = std::make_unique<Renderer>(*world_, cam, options_.render, where(config_));
  occupancy_ = std::make_unique<OccupancyMap>(*world_, bodyBand(config_));
  Pose2 start;
  if (options_.start) {
    start = *options_.start;
  } else {
    const auto s = occupancy_->freeStartPose(config_.geometry.radius);
    if (!s)
      throw InputError("world '" + world_->name() + "' has no free place for robot '" +
                       config_.name + "' (radius " + fmt(config_.geometry.radius) + " m)");
    start = *s;
  }
  checkStart(start);
  state_.pose = start;
}

void SimRobot::checkStart(const Pose2& p) const {
  const WorldBounds b = world_->bounds();
  if (!world_->insideXY(p.x(), p.y()))
    throw InputError("start pose (" + fmt(p.x()) + ", " + fmt(p.y()) + ") is outside world '" +
                     world_->name() + "' (x in [" + fmt(b.min_x) + ", " + fmt(b.max_x) +
                     "], y in [" + fmt(b.min_y) + ", " + fmt(b.max_y) + "])");
  const double c = occupancy_->clearance(p.x(), p.y());
  if (c < config_.geometry.radius)
    throw InputError("start pose (" + fmt(p.x()) + ", " + fmt(p.y()) +
                     ") is inside an obstacle of world '" + world_->name() + "': robot '" +
                     config_.name + "' (radius " + fmt(config_.geometry.radius) + " m) has only " +
                     fmt(c) +
                     " m of clearance there (`gnm sim world info` gives a free start pose)");
}

void SimRobot::start() {
  if (started_) return;
  started_ = true;
  wall_origin_ = SteadyClock().now() - clock_.now();
  last_command_time_ = clock_.now();
}

double SimRobot::clearance() const {
  return std::max(
      0.0, occupancy_->clearance(state_.pose.x(), state_.pose.y()) - config_.geometry.radius);
}

void SimRobot::command(const VelocityCommand& cmd) {
  held_ = kin_.clip(cmd);
  last_command_time_ = clock_.now();
}

void SimRobot::stop() {
  held_ = VelocityCommand::zero();
  state_.v = state_.vy = state_.w = 0;
}

std::vector<RobotEvent> SimRobot::pollEvents() {
  std::vector<RobotEvent> out;
  out.swap(events_);
  return out;
}

void SimRobot::physicsStep(double dt) {
  const double now = clock_.now();
  const bool holding = held_.v != 0 || held_.vy != 0 || held_.w != 0;
  if (holding && now - last_command_time_ > config_.driver.watchdog_timeout) {
    held_ = VelocityCommand::zero();
    events_.push_back(
        {RobotEvent::Kind::kInfo, now,
         "watchdog: no command for " + fmt(config_.driver.watchdog_timeout) + " s, base stopped"});
  }
  StepTwist twist;
  const BaseState next = kin_.step(state_, held_, dt, &twist);
  const double r = config_.geometry.radius;
  const double c_now = occupancy_->clearance(state_.pose.x(), state_.pose.y());
  const double c_next = occupancy_->clearance(next.pose.x(), next.pose.y());
  if (c_next < r && c_next < c_now) {
    // The disc would touch (or go further into) an obstacle: the base stops where it is.
    state_.v = state_.vy = state_.w = 0;
    held_ = VelocityCommand::zero();
    if (!in_contact_) {
      ++collisions_;
      events_.push_back({RobotEvent::Kind::kCollision, now + dt,
                         "collision at (" + fmt(state_.pose.x()) + ", " + fmt(state_.pose.y()) +
                             "): the base (radius " + fmt(r) + " m) touched an obstacle"});
    }
    in_contact_ = true;
    return;
  }
  // The odometry measures the motion the base made over the step, the damage's pull only when it
  // can see it (a gyro, a camera: not the encoders of the wheels that pull).
  const bool sees_bias = odom_.config().sees_actuation_bias;
  odom_.integrate(twist.v, twist.vy, twist.w + (sees_bias ? twist.w_bias : 0.0), dt);
  travelled_ += state_.pose.distanceTo(next.pose);
  state_ = next;
  if (in_contact_ && c_next >= r + occupancy_->resolution()) in_contact_ = false;
}

void SimRobot::advanceTo(double t) {
  if (!started_) throw std::logic_error("SimRobot: call start() before running the simulation");
  while (clock_.now() < t - 1e-12) {
    const double dt = std::min(kPhysicsDt, t - clock_.now());
    physicsStep(dt);
    clock_.set(clock_.now() + dt);
  }
  clock_.set(std::max(clock_.now(), t));
  if (realtime_) SteadyClock().sleepUntil(wall_origin_ + clock_.now());
}

std::optional<Frame> SimRobot::nextFrame(double timeout_s) {
  if (!started_) throw std::logic_error("SimRobot: call start() before nextFrame()");
  const double rate = config_.frame_rate;
  const double deadline = clock_.now() + std::max(0.0, timeout_s);
  // A tick the clock has already passed (someone slept past it) is gone.
  const long long due = static_cast<long long>(std::ceil(clock_.now() * rate - 1e-9));
  next_tick_ = std::max(next_tick_, due);
  for (;;) {
    const double t = static_cast<double>(next_tick_) / rate;
    if (t > deadline + 1e-9) {
      advanceTo(deadline);
      return std::nullopt;
    }
    advanceTo(t);
    const std::uint64_t seq = static_cast<std::uint64_t>(next_tick_);
    ++next_tick_;
    if (options_.degradations.drop_probability > 0 &&
        frame_rng_.chance(options_.degradations.drop_probability))
      continue;
    Frame f;
    renderer_->render(state_.pose, f.image);
    if (options_.degradations.anyImage())
      options_.degradations.applyToImage(f.image, mix64(options_.seed ^ mix64(seq)));
    f.stamp = t;
    f.odometry = odom_.pose();
    f.sequence = seq;
    return f;
  }
}

}  // namespace gnm::sim
