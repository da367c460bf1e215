#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

#include "core/pose.h"
#include "mapping/topo_map.h"
#include "robots/controllers/waypoint_controller.h"
#include "robots/robot_config.h"

namespace gnm {

struct TaughtPathOptions {
  // Share of the visual heading innovation (bearing to the reference node's image) taken each
  // step; innovations larger than max_heading_innovation are taken as mismatches and ignored.
  double heading_gain = 0.3;
  double max_heading_innovation = 0.6;  // rad
  // Along the path the pose is a one-dimensional Kalman filter: odometry drifts by
  // odometry_noise metres per square-root metre driven; a step forward of the localiser's
  // estimate puts the robot halfway to the node before it, uniformly uncertain over that
  // segment (sparse maps correct little, dense ones much). An innovation beyond
  // reanchor_distance and three standard deviations resets the pose to the localiser's.
  double odometry_noise = 0.1;
  double reanchor_distance = 1.0;  // m
  // A weak estimate (the caller says so: the model put even its best node far away, as it does
  // through a moved camera) is this many times less certain, never re-anchors, and is ignored
  // where it puts the robot behind its pose.
  double weak_variance_scale = 4.0;
  // A pose that a fix against a map image corrected (correctLateral or correctAlong) within
  // this many metres driven is geometry, not the model's guess: a localiser estimate beyond three
  // standard deviations of it is then a look-alike and is ignored, re-anchoring or not
  // (0: never). A robot really moved elsewhere stops getting fixes and is re-anchored once it
  // has driven this far.
  double fix_holds = 1.0;  // m
  // Sideways, the pose is a Kalman filter too: dead-reckoning loses lateral_drift metres per
  // square-root metre driven (a heading error turns into an offset), and a sideways fix against
  // a node's image (ParallaxPose) corrects it. A fix whose innovation, across or along, is
  // beyond max_fix_innovation is taken as wrong and ignored (along: and beyond 3 sigma).
  double lateral_drift = 0.03;
  double max_fix_innovation = 0.5;  // m
  // The camera may have turned on its mount since the teach (knocked, re-mounted): the visual
  // heading is then the camera's, and the body drifts sideways by that turn per metre. The turn
  // is a state of the sideways filter, with this prior standard deviation (rad; 0: not
  // estimated); the sideways fixes' drift estimates it, and it is taken out of the heading.
  double mount_yaw_sd = 0.05;
  // The heading the odometry integrates drifts too (the visual heading's own errors): the turn
  // state wanders by this many rad per square-root metre, so it also takes up slow heading
  // errors, and the sideways fixes weigh recent drift most.
  double heading_drift = 0.02;
  // The waypoints lead back to the line over this many metres along it (0: at once, to the
  // path's own points).
  double lateral_return = 1.0;  // m
  // A holonomic base steps sideways without turning, so nothing weaves: it returns over this
  // many metres instead.
  double holonomic_lateral_return = 0.5;  // m
  // The taught speed is replayed, but never slower than this share of max_v.
  double min_speed_fraction = 0.3;
};

// What the tracker proposes for one step.
struct TaughtPathStep {
  std::vector<NormalisedWaypoint> waypoints;  // along the taught path, one control period apart
  double remaining = 0;       // metres along the taught path from the robot to the path's end
  std::size_t reference = 0;  // the path index nearest the robot, whose image corrects heading
};

// Replays the taught traversal's geometry: the nodes' recorded odometry (never ground truth)
// gives the path's shape and the operator's speed; the robot's pose along it is dead-reckoned
// from its own odometry, nudged along-track when the localiser moves the estimate, its heading
// corrected by the visual bearing to the nearest node's image, and its sideways offset by fixes
// against that image (ParallaxPose). Sideways, a Kalman filter holds the offset and the camera's
// turn on its mount, which the visual heading cannot see and the fixes' drift reveals. The
// waypoints it proposes have the model's format, so they blend with the GNM's and go to the same
// controller.
// Nodes joined by a linked edge (another traversal) are taken to be at the same pose.
class TaughtPathTracker {
 public:
  TaughtPathTracker(const TopoMap& map, const RobotConfig& robot, TaughtPathOptions options = {});

  // A new path. The pose carries over, expressed on the new path, where the new path holds the
  // node the robot was nearest or another node of its traversal (a replan from a look-alike
  // estimate must not throw away what odometry knows), and the next estimate is weighed against
  // it as any forward one is; else it is forgotten. An empty path forgets it. Paths with a node
  // lacking odometry are not tracked.
  void setPath(const std::vector<NodeId>& path);
  bool available() const { return available_; }

  // Dead-reckons with the robot's odometry and moves toward the localiser's estimate (index
  // into the path); returns the path index whose image should correct the heading.
  std::optional<std::size_t> predict(std::size_t estimate, const Pose2& odometry,
                                     bool weak = false);
  // Dead-reckons alone, while the localiser has nothing to say; returns the path index nearest
  // the robot (which the next predict() takes as the last estimate).
  std::optional<std::size_t> deadReckon(const Pose2& odometry);
  // `bearing`: rad, + left, the turn that faces the robot the way path[reference]'s image faces.
  void correctHeading(std::size_t reference, double bearing);
  // `robot`: the robot's pose seen from path[reference]'s recorded pose, measured from the
  // images with `lateral_sd` (m) sideways; only its sideways component is taken.
  void correctLateral(std::size_t reference, const Pose2& robot, double lateral_sd);
  // The same fix along the path (`along_sd` m): a Kalman step of the along-track pose, ignored
  // beyond three standard deviations and max_fix_innovation (a wrong fix; the localiser's
  // estimates re-anchor a robot that is really elsewhere).
  void correctAlong(std::size_t reference, const Pose2& robot, double along_sd);
  // The waypoints (count of them) from the robot's current pose; nullopt when not available.
  std::optional<TaughtPathStep> propose(std::size_t count) const;

  // rad, + left: the camera's estimated turn on its mount against the teach (kept across paths).
  double mountYaw() const { return mount_yaw_; }

  // The robot's pose in the path frame (path[0]'s recorded pose at the origin), when tracking.
  std::optional<Pose2> pose() const { return pose_; }
  // rad, + left: the turn from the robot's heading to the heading the path's last node was
  // taught with, when tracking.
  std::optional<double> turnToEndHeading() const;

 private:
  double speedAt(double arc) const;
  Pose2 poseAt(double arc) const;
  double project(std::size_t near) const;
  Pose2 localisedAt(std::size_t index) const;
  double localisationVariance(std::size_t index) const;
  std::size_t nearestIndex(double arc) const;
  // Puts the pose on the new path from `from_node`, the pose seen from map node `node`.
  bool carryOver(NodeId node, const Pose2& from_node);
  // The sideways filter's prediction over `distance` metres driven.
  void driveSideways(double distance);
  // A fix's offset from the pose, along (x) and across (y) the path at the reference node.
  Eigen::Vector2d fixInnovation(std::size_t reference, const Pose2& robot) const;
  void resetSideways();

  const TopoMap& map_;
  RobotConfig robot_;
  TaughtPathOptions options_;
  bool available_ = false;
  std::vector<NodeId> path_;
  std::vector<Pose2> nodes_;   // the path's nodes in the path frame
  std::vector<double> arc_;    // metres along the path to each node
  std::vector<double> speed_;  // taught speed on the segment ending at each node (m/s)
  std::optional<Pose2> pose_;
  std::optional<Pose2> last_odometry_;
  std::optional<std::size_t> last_estimate_;
  double along_variance_ = 0;    // m^2, of the pose along the path
  double lateral_variance_ = 0;  // m^2, across it
  double mount_yaw_ = 0;         // rad
  double mount_variance_ = 0;    // rad^2
  double lateral_mount_ = 0;     // m rad, their covariance
  double before_first_ = 0;      // m from the node before path[0] in its traversal (0: none)
  bool heading_initialised_ = false;
  bool carried_ = false;  // the pose came over from the previous path; no estimate since
  // m driven since a fix was last taken (infinite: none)
  double since_fix_ = std::numeric_limits<double>::infinity();
};

}  // namespace gnm
