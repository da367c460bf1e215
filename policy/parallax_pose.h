#pragma once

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
};

// What two map images give every fix against them (ParallaxPose::landmarks): A's corners that
// tracked into B and triangulated, with their points in A's level camera frame.
struct ParallaxLandmarks {
  cv::Mat grey_a;                    // A at the camera's size, the corners' image
  std::vector<cv::Point2f> corners;  // in A, pixels
  std::vector<cv::Point3d> points;   // one a corner: x right, y down, z forward (m)
};

// Where the current camera is, in the plane, relative to the camera that took a map image.
struct ParallaxFix {
  Pose2 camera;             // the current camera in map image A's camera frame (x fwd, y left)
  double lateral_sd = 0.0;  // m, of camera.y()
  double along_sd = 0.0;    // m, of camera.x()
  double yaw_sd = 0.0;      // rad, of camera.yaw()
  int points = 0;           // observations the fix rests on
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

  // `b_in_a`: camera B's pose in camera A's frame (BGR or grey images, any size). The same two
  // map images give the same landmarks, so a caller fixing many frames against them keeps these.
  ParallaxLandmarks landmarks(const cv::Mat& a, const cv::Mat& b, const Pose2& b_in_a) const;
  // nullopt when too few landmarks track into the current frame and fit, or the fit is
  // uncertain sideways or far from A.
  std::optional<ParallaxFix> estimate(const cv::Mat& current, const ParallaxLandmarks& map) const;
  std::optional<ParallaxFix> estimate(const cv::Mat& current, const cv::Mat& a, const cv::Mat& b,
                                      const Pose2& b_in_a) const;

 private:
  // A's ray and B's ray (each in its own level frame) to one feature; the point, in A's frame.
  std::optional<cv::Point3d> triangulate(const cv::Vec3d& ray_a, const cv::Vec3d& ray_b,
                                         const Pose2& b_in_a) const;
  // The current camera from its rays to known points.
  std::optional<ParallaxFix> solve(const std::vector<cv::Point3d>& points,
                                   const std::vector<cv::Vec3d>& rays) const;

  const FeatureMatcher& matcher_;
  ParallaxPoseOptions options_;
};

}  // namespace gnm
