#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/pose.h"

namespace gnm {

// A scripted teleoperation: what a "human" at the controls does, as a YAML file. Either
//
//   format: gnm-teleop-path/1
//   world: office.ot          # optional, the world it was planned in (informational)
//   robot: locobot            # optional, the robot it was planned for (informational)
//   start: [1.0, 2.0, 0.0]    # optional start pose: world x, y (m), yaw (rad, from +x)
//   speed: 0.2                # optional, m/s; default the robot's max_v, and at most half the
//                             # lookahead a frame (faster, pure pursuit orbits the path)
//   lookahead: 0.6            # optional, m, pure pursuit lookahead (default 0.6)
//   goal_tolerance: 0.25      # optional, m, done this close to the last waypoint (default 0.25)
//   waypoints:                # world x, y in metres, in driving order (at least 2)
//     - [1.0, 2.0]
//     - [1.5, 2.2]
//
// followed by pure pursuit on the true pose (the scripted driver sees the world, as a person
// at the controls does), or timed body-velocity segments, driven open loop:
//
//   format: gnm-teleop-path/1
//   segments:                 # v (m/s), w (rad/s), optional vy (m/s, holonomic), duration (s)
//     - {v: 0.2, w: 0.0, duration: 3.0}
//     - {v: 0.1, w: 0.3, duration: 2.0}
//
// `gnm sim world route` writes the first form. Unknown keys are errors.
struct TeleopPath {
  static constexpr const char* kFormat = "gnm-teleop-path/1";

  struct Segment {
    double v = 0, vy = 0, w = 0, duration = 0;
  };

  std::string file;
  std::string world;
  std::string robot;
  std::optional<Pose2> start;
  std::optional<double> speed;
  double lookahead = 0.6;
  double goal_tolerance = 0.25;
  std::vector<Eigen::Vector2d> waypoints;
  std::vector<Segment> segments;

  bool timed() const { return !segments.empty(); }
  // Waypoint path length (m), or the sum of |v| * duration for segments.
  double length() const;
  double duration() const;  // sum of segment durations (0 for waypoints)

  // Reads and validates a file; ConfigError naming file:line and key on any problem.
  static TeleopPath load(const std::string& path);
  void save(const std::string& path) const;
};

// Points of a trajectory file for drawing: a teleop path (.yaml/.yml: its waypoints) or a CSV
// with a header naming columns x and y (as `gnm sim drive --log` writes). InputError otherwise.
std::vector<Eigen::Vector2d> loadTrajectoryPoints(const std::string& path);

}  // namespace gnm
