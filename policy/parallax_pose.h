#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "core/pose.h"
#include "policy/feature_matcher.h"

namespace gnm {

struct ParallaxPoseOptions {
  int corners = 400;              // corners of A tracked
  int min_points = 12;            // inlier observations needed for a fix
  double min_parallax_deg = 0.5;  // triangulated points seen under less are too uncertain
  double max_depth = 25.0;        // m
  double inlier_pixels = 2.5;     // reprojection error above which a match is a mismatch
  double max_lateral_sd = 0.15;   // m: a fix less certain sideways is not returned
  double max_offset = 2.0;        // m: a fix farther from the map image is not believed
  // Fixes from the robot's own motion (estimateFromMotion): the two frames' camera centres at
  // least this far apart, and their motion's direction, measured from the frames, within
  // max_motion_turn of the odometry's (a camera moved on its mount turns it by that much).
  double min_baseline = 0.08;         // m
  double mount_prior_deg = 10.0;      // sd of the camera's turn on its mount, for that direction
  double max_motion_turn_deg = 25.0;  // the measured direction farther off is a failed fit
  double baseline_scale_sd = 0.1;     // share of the fix's offset: odometry's and depth's error
};

// What two map images give every fix against them (ParallaxPose::landmarks): A's corners that
// tracked into B and triangulated, with their points in A's level camera frame.
struct ParallaxLandmarks {
  cv::Mat grey_a;                     // A at the camera's size, the corners' image
  std::vector<cv::Point2f> detected;  // every corner found in A, pixels
  std::vector<cv::Point2f> corners;   // those that triangulated with B, pixels
  std::vector<cv::Point3d> points;    // one a corner: x right, y down, z forward (m)
};

// Where the current camera is, in the plane, relative to the camera that took a map image.
struct ParallaxFix {
  Pose2 camera;             // the current camera in map image A's camera frame (x fwd, y left)
  double lateral_sd = 0.0;  // m, of camera.y()
  double along_sd = 0.0;    // m, of camera.x()
  double yaw_sd = 0.0;      // rad, of camera.yaw()
  int points = 0;           // observations the fix rests on
  // From the robot's own motion (estimateFromMotion): its structure rests on a short baseline,
  // and its along-path part is the loosest (a corridor's far points leave it a few tenths of a
  // metre out at times; along_sd allows for the depths, and the taught path's gates for more).
  bool from_motion = false;
};

// What the robot's motion so far says about the camera's direction of travel, which a camera
// turned or tilted on its mount sees off its axis by that turn: the epipolar evidence of the
// frame pairs so far, in a frame whose z axis is the odometry's direction of travel (where
// the turn is a constant). The caller keeps it across steps; it starts empty.
struct MotionEvidence {
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  int pairs = 0;
};

// The current camera's planar pose relative to a map image A, from the corners A shares with a
// second map image B whose pose relative to A is known (the teach traversal's odometry): corners
// of A are tracked into B and into the current frame (pyramidal Lucas-Kanade, kept when they
// track back to where they started), triangulated from A and B (midpoint of the two rays, kept
// when the rays pass within inlier_pixels of each other), and the current camera is found from
// its rays to them (PnP in RANSAC, six degrees of freedom, so a camera tilted or lowered on its
// mount is fitted too) and projected into the plane. ORB matches at 160x120 were too few and
// too often wrong for this; tracked corners are many and sub-pixel. Unlike the median bearing,
// which mixes a heading error with a sideways offset (near features shift with both), this
// separates them: a camera turned on its mount reads the same offset as a nominal one.
class ParallaxPose {
 public:
  explicit ParallaxPose(const FeatureMatcher& matcher, ParallaxPoseOptions options = {});
  const ParallaxPoseOptions& options() const { return options_; }

  // `b_in_a`: camera B's pose in camera A's frame (BGR or grey images, any size). The same two
  // map images give the same landmarks, so a caller fixing many frames against them keeps these.
  ParallaxLandmarks landmarks(const cv::Mat& a, const cv::Mat& b, const Pose2& b_in_a) const;
  // nullopt when too few landmarks track into the current frame and fit, or the fit is
  // uncertain sideways or far from A.
  std::optional<ParallaxFix> estimate(const cv::Mat& current, const ParallaxLandmarks& map) const;
  std::optional<ParallaxFix> estimate(const cv::Mat& current, const cv::Mat& a, const cv::Mat& b,
                                      const Pose2& b_in_a) const;
  // The same fix where A and B share too few corners (map nodes a metre apart, a camera near
  // the floor): the structure comes from the robot's own last frames instead. A's corners are
  // tracked into an earlier frame and the current one, triangulated over the odometry between
  // them (`current_in_previous`, the camera's motion; its direction is measured from the frames
  // themselves, so a camera turned or pitched on its mount does not bend the baseline), and A's
  // camera is found against those points; the current camera follows from it.
  // `evidence` gathers the direction's evidence from each pair tried (the robot driving
  // forward).
  std::optional<ParallaxFix> estimateFromMotion(const cv::Mat& previous, const cv::Mat& current,
                                                const Pose2& current_in_previous,
                                                const ParallaxLandmarks& map,
                                                MotionEvidence& evidence) const;

 private:
  // A camera found from its rays to known points: X_camera = rotation X + translation.
  struct CameraFit {
    cv::Matx33d rotation;
    cv::Vec3d translation;
    std::vector<cv::Point3d> inliers;  // the points the fit rests on, in their own frame
  };

  // A's ray and B's ray (each in its own frame) to one feature, with B's rotation into A's
  // frame and its centre there; the point, in A's frame.
  std::optional<cv::Point3d> triangulate(const cv::Vec3d& ray_a, const cv::Vec3d& ray_b,
                                         const cv::Matx33d& rotation_b,
                                         const cv::Vec3d& centre_b) const;
  // The camera that sees the points along the rays (PnP in RANSAC, then refined on the inliers).
  std::optional<CameraFit> fit(const std::vector<cv::Point3d>& points,
                               const std::vector<cv::Vec3d>& rays) const;
  // The current camera from its rays to known points (in A's frame).
  std::optional<ParallaxFix> solve(const std::vector<cv::Point3d>& points,
                                   const std::vector<cv::Vec3d>& rays) const;
  // The covariance of the planar pose (forward, left, yaw) of a camera at `centre` (forward,
  // left in A's frame) from its azimuths to `points` (in A's frame), at the tolerance's noise
  // (times 1 / sqrt(weight) for each point, when given); nullopt when a point is behind it or
  // the pose is not determined.
  std::optional<Eigen::Matrix3d> covariance(const std::vector<cv::Point3d>& points,
                                            const Eigen::Vector2d& centre,
                                            const std::vector<double>& weights = {}) const;
  // The direction of the camera's motion from one frame to the next (unit, in the first's
  // frame), from the rays of features seen in both, the rotation between them and the evidence
  // of earlier pairs (which this pair's agreeing features join), drawn toward the odometry's
  // direction (`heading`: its angle in the plane, left of forward) by the mount prior.
  std::optional<cv::Vec3d> motionDirection(const std::vector<cv::Vec3d>& rays_previous,
                                           const std::vector<cv::Vec3d>& rays_current,
                                           const cv::Matx33d& rotation, double heading,
                                           MotionEvidence& evidence) const;

  const FeatureMatcher& matcher_;
  ParallaxPoseOptions options_;
};

}  // namespace gnm
