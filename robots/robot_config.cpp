#include "robots/robot_config.h"

#include <map>
#include <sstream>

#include "robots/controllers/make_controller.h"
#include "robots/driver_registry.h"

namespace gnm {
namespace {

constexpr double kMaxPinholeFovDeg = 170.0;  // beyond this a pinhole image is mostly stretch
constexpr double kMaxFisheyeFovDeg = 200.0;  // the equidistant model the renderer supports
constexpr int kMaxImageSide = 4096;
// Physical bounds: beyond them a number is a unit mistake or a typo, never a robot.
constexpr double kMaxMountHeight = 100.0;     // m: a quadrotor's flying altitude at most
constexpr double kMaxOffset = 10.0;           // m from the base centre
constexpr double kMaxRadius = 10.0;           // m
constexpr double kMaxWheelbase = 10.0;        // m
constexpr double kMaxSpeed = 50.0;            // m/s
constexpr double kMaxTurnRate = 100.0;        // rad/s
constexpr double kMaxAcceleration = 1000.0;   // m/s^2 and rad/s^2
constexpr double kMaxFrameRate = 1000.0;      // Hz
constexpr double kMaxVelocityLag = 10.0;      // s
constexpr double kMaxWatchdogTimeout = 10.0;  // s: a base must not coast longer on a stale command
constexpr double kMaxFrameGrace = 10.0;       // s
constexpr double kMaxLookahead = 100.0;       // m
constexpr double kMaxGain = 1000.0;
constexpr int kMaxWaypointIndex = 1000;

CameraConfig readCamera(const ConfigNode& n) {
  n.allowOnly(
      {"width", "height", "model", "fov_deg", "mount_height", "pitch_deg", "yaw_deg", "offset"});
  CameraConfig c;
  c.width = n.integer("width", NumberRange::closed(1, kMaxImageSide));
  c.height = n.integer("height", NumberRange::closed(1, kMaxImageSide));
  c.model = n.choice("model", {"pinhole", "fisheye"}) == "fisheye" ? CameraModel::kFisheye
                                                                   : CameraModel::kPinhole;
  if (c.model == CameraModel::kFisheye) {
    const double fov = n.number("fov_deg", NumberRange::leftOpen(0, kMaxFisheyeFovDeg));
    c.fov_deg = fov;
  } else {
    c.fov_deg = n.number("fov_deg", NumberRange::leftOpen(0, kMaxPinholeFovDeg));
  }
  c.mount_height = n.number("mount_height", NumberRange::closed(0, kMaxMountHeight));
  c.pitch_deg = n.numberOr("pitch_deg", 0.0, NumberRange::closed(-90, 90));
  c.yaw_deg = n.numberOr("yaw_deg", 0.0, NumberRange::closed(-180, 180));
  if (n.has("offset")) {
    const auto v = n.numbers("offset", 2, NumberRange::closed(-kMaxOffset, kMaxOffset));
    c.offset = Eigen::Vector2d(v[0], v[1]);
  }
  return c;
}

GeometryConfig readGeometry(const ConfigNode& n, DriveType drive) {
  n.allowOnly({"radius", "wheelbase", "max_steer_deg"});
  GeometryConfig g;
  g.radius = n.number("radius", NumberRange::leftOpen(0, kMaxRadius));
  if (drive == DriveType::kAckermann) {
    g.wheelbase = n.number("wheelbase", NumberRange::leftOpen(0, kMaxWheelbase));
    g.max_steer_deg = n.number("max_steer_deg", {0.0, 90.0, true, true});
  } else {
    if (n.has("wheelbase")) n.fail("wheelbase", "only an ackermann drive has a wheelbase");
    if (n.has("max_steer_deg")) n.fail("max_steer_deg", "only an ackermann drive steers");
  }
  return g;
}

ControllerConfig readController(const ConfigNode& n) {
  const ControllerRegistry& controllers = controllerRegistry();
  ControllerConfig c;
  c.type = n.choice("type", controllers.names());
  std::vector<std::string> allowed = {"type", "waypoint_index"};
  const auto& keys = controllers.find(c.type)->keys;
  allowed.insert(allowed.end(), keys.begin(), keys.end());
  n.allowOnly(allowed);
  c.waypoint_index =
      n.integerOr("waypoint_index", c.waypoint_index, NumberRange::closed(0, kMaxWaypointIndex));
  c.lookahead = n.numberOr("lookahead", c.lookahead, NumberRange::closed(0, kMaxLookahead));
  c.gain = n.numberOr("gain", c.gain, NumberRange::leftOpen(0, kMaxGain));
  return c;
}

DriverConfig readDriver(const ConfigNode& n) {
  DriverConfig d;
  const DriverRegistry& drivers = driverRegistry();
  d.type = n.choice("type", drivers.names());
  const DriverEntry& driver = *drivers.find(d.type);
  std::vector<std::string> allowed = {"type", "watchdog_timeout"};
  if (driver.can_stall) allowed.push_back("frame_grace");
  allowed.insert(allowed.end(), driver.keys.begin(), driver.keys.end());
  n.allowOnly(allowed);
  d.watchdog_timeout = n.numberOr("watchdog_timeout", d.watchdog_timeout,
                                  NumberRange::leftOpen(0, kMaxWatchdogTimeout));
  if (n.has("frame_grace"))
    d.frame_grace = n.number("frame_grace", NumberRange::leftOpen(0, kMaxFrameGrace));
  d.settings = n;
  return d;
}

// Beyond these an `odometry:` value is surely a unit mistake (a percentage written as 2 for 2%,
// degrees for radians): a relative error of 100% or a yaw bias of a radian per second.
constexpr double kMaxRelativeError = 1.0;
constexpr double kMaxYawDrift = 1.0;    // rad/s
constexpr double kMaxRandomWalk = 1.0;  // m per sqrt(m), rad per sqrt(m) or per sqrt(rad)

OdometrySource odometrySourceOf(const std::string& name) {
  return name == "visual"   ? OdometrySource::kVisual
         : name == "legged" ? OdometrySource::kLegged
                            : OdometrySource::kWheel;
}

}  // namespace

const char* toString(OdometrySource source) {
  switch (source) {
    case OdometrySource::kWheel:
      return "wheel";
    case OdometrySource::kVisual:
      return "visual";
    case OdometrySource::kLegged:
      return "legged";
  }
  return "?";
}

OdometryConfig defaultOdometry(OdometrySource source) {
  OdometryConfig o;  // the struct's own values are the wheel odometry's
  o.source = source;
  switch (source) {
    case OdometrySource::kWheel:
      break;
    case OdometrySource::kVisual:
      // Optical flow / VIO: scale from the height or feature depth estimate, random walk in
      // position and heading, the gyro's bias; it sees the body's real motion.
      o.scale_error = 0.05;
      o.yaw_scale_error = 0.02;
      o.yaw_drift = 0.002;
      o.slip_per_sqrt_m = 0.03;
      o.heading_walk_per_sqrt_m = 0.01;
      o.turn_walk_per_sqrt_rad = 0.01;
      o.sees_actuation_bias = true;
      break;
    case OdometrySource::kLegged:
      // Kinematic-inertial: foot slip and leg-length errors in distance, a gyro for the heading.
      o.scale_error = 0.03;
      o.yaw_scale_error = 0.02;
      o.yaw_drift = 0.001;
      o.slip_per_sqrt_m = 0.02;
      o.heading_walk_per_sqrt_m = 0.005;
      o.turn_walk_per_sqrt_rad = 0.01;
      o.sees_actuation_bias = true;
      break;
  }
  return o;
}

OdometryConfig defaultOdometryFor(DriveType drive) {
  return defaultOdometry(drive == DriveType::kHolonomic ? OdometrySource::kVisual
                                                        : OdometrySource::kWheel);
}

OdometryConfig OdometryConfig::perfect(OdometrySource source) {
  OdometryConfig o;
  o.source = source;
  o.scale_error = o.yaw_scale_error = o.yaw_drift = 0;
  o.slip_per_sqrt_m = o.heading_walk_per_sqrt_m = o.turn_walk_per_sqrt_rad = 0;
  return o;
}

bool OdometryConfig::isPerfect() const {
  return scale_error == 0 && yaw_scale_error == 0 && yaw_drift == 0 && slip_per_sqrt_m == 0 &&
         heading_walk_per_sqrt_m == 0 && turn_walk_per_sqrt_rad == 0;
}

std::string OdometryConfig::describe() const {
  std::ostringstream os;
  os << toString(source) << ": scale " << scale_error * 100 << "%, yaw scale "
     << yaw_scale_error * 100 << "%, yaw drift " << yaw_drift << " rad/s, slip " << slip_per_sqrt_m
     << " m/sqrt(m), heading walk " << heading_walk_per_sqrt_m << " rad/sqrt(m), turn walk "
     << turn_walk_per_sqrt_rad << " rad/sqrt(rad), "
     << (sees_actuation_bias ? "sees" : "does not see") << " actuation damage";
  return os.str();
}

OdometryConfig OdometryConfig::fromNode(const ConfigNode& n, const OdometryConfig& defaults) {
  n.allowOnly({"source", "scale_error", "yaw_scale_error", "yaw_drift", "slip_per_sqrt_m",
               "heading_walk_per_sqrt_m", "turn_walk_per_sqrt_rad", "sees_actuation_bias"});
  OdometryConfig o = defaults;
  if (n.has("source")) {
    const OdometrySource source =
        odometrySourceOf(n.choice("source", {"wheel", "visual", "legged"}));
    if (source != defaults.source) o = defaultOdometry(source);
  }
  const NumberRange relative = NumberRange::closed(0, kMaxRelativeError);
  const NumberRange walk = NumberRange::closed(0, kMaxRandomWalk);
  o.scale_error = n.numberOr("scale_error", o.scale_error, relative);
  o.yaw_scale_error = n.numberOr("yaw_scale_error", o.yaw_scale_error, relative);
  o.yaw_drift = n.numberOr("yaw_drift", o.yaw_drift, NumberRange::closed(0, kMaxYawDrift));
  o.slip_per_sqrt_m = n.numberOr("slip_per_sqrt_m", o.slip_per_sqrt_m, walk);
  o.heading_walk_per_sqrt_m =
      n.numberOr("heading_walk_per_sqrt_m", o.heading_walk_per_sqrt_m, walk);
  o.turn_walk_per_sqrt_rad = n.numberOr("turn_walk_per_sqrt_rad", o.turn_walk_per_sqrt_rad, walk);
  o.sees_actuation_bias = n.booleanOr("sees_actuation_bias", o.sees_actuation_bias);
  return o;
}

const char* toString(DriveType drive) {
  switch (drive) {
    case DriveType::kDifferential:
      return "differential";
    case DriveType::kAckermann:
      return "ackermann";
    case DriveType::kHolonomic:
      return "holonomic";
  }
  return "?";
}

const char* toString(CameraModel model) {
  return model == CameraModel::kFisheye ? "fisheye" : "pinhole";
}

RobotConfig RobotConfig::load(const std::string& path) {
  RobotConfig r = fromNode(ConfigNode::loadFile(path));
  r.file = path;
  return r;
}

RobotConfig RobotConfig::fromNode(const ConfigNode& root) {
  root.allowOnly({"name", "description", "sources", "drive", "max_v", "max_w", "frame_rate",
                  "max_acc", "max_alpha", "velocity_lag", "geometry", "camera", "controller",
                  "driver", "odometry"});
  RobotConfig r;
  r.file = root.file();
  r.name = root.string("name");
  r.description = root.stringOr("description", "");
  if (root.has("sources")) r.sources = root.strings("sources");
  const std::string drive = root.choice("drive", {"differential", "ackermann", "holonomic"});
  r.drive = drive == "ackermann"   ? DriveType::kAckermann
            : drive == "holonomic" ? DriveType::kHolonomic
                                   : DriveType::kDifferential;
  r.max_v = root.number("max_v", NumberRange::leftOpen(0, kMaxSpeed));
  r.max_w = root.number("max_w", NumberRange::leftOpen(0, kMaxTurnRate));
  r.frame_rate = root.number("frame_rate", NumberRange::leftOpen(0, kMaxFrameRate));
  r.max_acc = root.numberOr("max_acc", r.max_acc, NumberRange::leftOpen(0, kMaxAcceleration));
  r.max_alpha = root.numberOr("max_alpha", r.max_alpha, NumberRange::leftOpen(0, kMaxAcceleration));
  r.velocity_lag =
      root.numberOr("velocity_lag", r.velocity_lag, NumberRange::closed(0, kMaxVelocityLag));
  r.geometry = readGeometry(root.child("geometry"), r.drive);
  r.camera = readCamera(root.child("camera"));
  if (auto c = root.optionalChild("controller")) {
    r.controller = readController(*c);
  } else if (r.drive == DriveType::kHolonomic) {
    r.controller.type = "holonomic";
  }
  if (auto d = root.optionalChild("driver")) r.driver = readDriver(*d);
  r.odometry = defaultOdometryFor(r.drive);
  if (auto o = root.optionalChild("odometry")) {
    r.odometry = OdometryConfig::fromNode(*o, r.odometry);
    r.odometry_from_file = true;
  }
  return r;
}

}  // namespace gnm
