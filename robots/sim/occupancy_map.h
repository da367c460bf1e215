#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>

#include "core/pose.h"
#include "robots/robot_config.h"
#include "robots/sim/world.h"

namespace gnm::sim {

// The heights (metres above the ground) at which a world's voxels are obstacles for a base.
struct BodyBand {
  double z_lo = 0.05;
  double z_hi = 0.5;
};

// Voxels lower than this are not obstacles (kerb-less floors, a scan's ground noise).
constexpr double kGroundClearance = 0.05;
// A base reaches this far above its camera, and is at least kMinBodyHeight tall.
constexpr double kBodyAboveCamera = 0.1;
constexpr double kMinBodyHeight = 0.3;
// The band a robot's body sweeps: from kGroundClearance to max(kMinBodyHeight, camera mount
// height + kBodyAboveCamera). A quadrotor is treated like a column from the ground to its
// flying height: conservative, it never flies over anything.
BodyBand bodyBand(const RobotConfig& robot);

// A 2D obstacle map of a world for one body band, one cell per voxel column, with the clearance
// (distance to the nearest obstacle or the world's edge) precomputed by a Euclidean distance
// transform: a disc of radius r at (x, y) is free exactly when clearance(x, y) >= r. Collision
// checks for the simulated base and validity checks for route planning both use it.
class OccupancyMap {
 public:
  OccupancyMap(const World& world, const BodyBand& band);

  double resolution() const { return res_; }
  int width() const { return blocked_.cols; }
  int height() const { return blocked_.rows; }
  const BodyBand& band() const { return band_; }
  bool inside(double x, double y) const;
  // Cell of a point; (-1, -1) outside.
  Eigen::Vector2i cellOf(double x, double y) const;
  Eigen::Vector2d centreOf(const Eigen::Vector2i& cell) const;
  bool blockedCell(int cx, int cy) const { return blocked_.at<std::uint8_t>(cy, cx) != 0; }
  // Metres from (x, y) to the nearest obstacle column (or the world's edge); 0 inside an
  // obstacle or outside the world.
  double clearance(double x, double y) const;
  bool discFree(double x, double y, double radius) const { return clearance(x, y) >= radius; }
  // Largest clearance anywhere (0 if the world is all obstacle).
  double maxClearance() const { return max_clearance_; }

  // A pose where a disc of `radius` is free: the cell nearest the world's centre with clearance
  // >= radius + margin (or, failing that, >= radius), facing the direction with the longest
  // free run. nullopt when no such cell exists.
  std::optional<Pose2> freeStartPose(double radius, double margin = 0.3) const;
  // Shortest 8-connected path lengths (metres) over cells free for `radius` from a start cell;
  // CV_32F, -1 for unreachable.
  cv::Mat geodesicFrom(const Eigen::Vector2i& start, double radius) const;
  // How far (metres) a disc of `radius` can move from (x, y) along `yaw` before touching.
  double freeRun(double x, double y, double yaw, double radius, double max_dist) const;

 private:
  double res_;
  double origin_x_, origin_y_;
  BodyBand band_;
  cv::Mat blocked_;    // CV_8U, rows = y cells, cols = x cells; 1 = obstacle
  cv::Mat clearance_;  // CV_32F metres
  double max_clearance_ = 0;
};

}  // namespace gnm::sim
