#pragma once

#include <Eigen/Core>
#include <limits>
#include <vector>

#include "core/pose.h"
#include "robots/robot.h"

namespace gnm {

// Follows a polyline of world points with pure pursuit: steer on the arc through the point
// `lookahead` metres further along the path than the closest point, at `speed`, slowing where
// the arc is tighter than max_w allows and near the end. Bases that can turn in place do so
// when the target is more than kTurnInPlace off the heading; others (ackermann) drive the
// tightest arc they can.
class PurePursuit {
 public:
  static constexpr double kTurnInPlace = 1.0;  // rad

  struct Params {
    double speed = 0.2;                                              // m/s
    double lookahead = 0.6;                                          // m
    double goal_tolerance = 0.25;                                    // m
    double max_w = 0.5;                                              // rad/s
    double max_curvature = std::numeric_limits<double>::infinity();  // 1/m (ackermann)
    bool turn_in_place = true;
  };

  PurePursuit(std::vector<Eigen::Vector2d> path, Params params);

  // The command for the current pose; zero once the end is reached.
  VelocityCommand step(const Pose2& pose);
  bool reached() const { return reached_; }
  // Arc length (m) along the path of the closest point so far.
  double progress() const { return progress_; }
  double length() const { return cumulative_.back(); }

 private:
  Eigen::Vector2d pointAt(double s) const;

  std::vector<Eigen::Vector2d> path_;
  std::vector<double> cumulative_;
  Params p_;
  std::size_t segment_ = 0;
  double progress_ = 0;
  bool reached_ = false;
};

}  // namespace gnm
