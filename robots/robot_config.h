#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/config_node.h"

namespace gnm {

enum class DriveType { kDifferential, kAckermann, kHolonomic };
enum class CameraModel { kPinhole, kFisheye };

const char* toString(DriveType drive);
const char* toString(CameraModel model);

struct CameraConfig {
  int width = 160;
  int height = 120;
  CameraModel model = CameraModel::kPinhole;
  double fov_deg = 90.0;       // horizontal field of view (fisheye: full angle, equidistant)
  double mount_height = 0.5;   // metres above the ground (a quadrotor: its flying altitude)
  double pitch_deg = 0.0;      // positive tilts the camera down
  double yaw_deg = 0.0;        // positive turns the camera left of the robot's heading
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();  // forward, left of the base centre (m)
};

struct GeometryConfig {
  double radius = 0.2;          // footprint radius used for collision (m)
  double wheelbase = 0.0;       // ackermann only (m)
  double max_steer_deg = 0.0;   // ackermann only
};

// Which waypoint the controller tracks and how. "authors" is the drive-any-robot conversion
// (v = dx / DT, w = atan(dy / dx) / DT), "pure_pursuit" follows the arc and respects the
// steering limit, "holonomic" commands planar velocity directly.
struct ControllerConfig {
  std::string type = "authors";
  int waypoint_index = 2;     // 0-based index into the predicted waypoints
  double lookahead = 0.0;     // pure pursuit: minimum lookahead distance (m); 0 = the waypoint's
  double gain = 1.0;          // holonomic: proportional gain on the position error
};

// The driver section: its type plus the driver's own settings, which the driver reads (and
// which the loader has already checked against the keys that driver understands).
struct DriverConfig {
  std::string type = "sim";
  double watchdog_timeout = 0.5;  // seconds without a command before the driver stops the base
  std::optional<ConfigNode> settings;
};

// A robot as the rest of the system sees it. The authors' keys keep their meaning: max_v (m/s),
// max_w (rad/s), frame_rate (Hz, the rate at which observations are taken and commands sent).
struct RobotConfig {
  std::string name;
  std::string description;
  std::vector<std::string> sources;  // where the numbers come from
  std::string file;                  // the file it was read from, if any

  DriveType drive = DriveType::kDifferential;
  double max_v = 0.2;
  double max_w = 0.5;
  double frame_rate = 4.0;
  double max_acc = 1.0;        // m/s^2
  double max_alpha = 2.0;      // rad/s^2
  double velocity_lag = 0.0;   // s, first-order lag of the base's velocity response
  GeometryConfig geometry;
  CameraConfig camera;
  ControllerConfig controller;
  DriverConfig driver;

  // Reads and validates a robot file; every problem is a ConfigError naming file:line and key.
  static RobotConfig load(const std::string& path);
  static RobotConfig fromNode(const ConfigNode& root);

  // One metre of travel per normalised waypoint unit at top speed: max_v / frame_rate.
  double metresPerWaypointUnit() const { return max_v / frame_rate; }
};

}  // namespace gnm
