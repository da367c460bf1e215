#pragma once

#include <opencv2/core.hpp>
#include <optional>

#include "policy/feature_matcher.h"
#include "robots/robot_config.h"

namespace gnm {

struct BearingEstimate {
  double bearing = 0.0;  // rad, + left: turn this much to face the way the target image faces
  int matches = 0;       // feature matches the median was taken over
};

// How far the robot's heading is off the heading a map image was taken with, from the images
// alone: the median change in azimuth of matched ORB features between the current frame and the
// target, through the robot's camera model (pinhole or equidistant fisheye). This is the
// bearing-only teach-and-repeat rule (Krajnik et al., "Simple yet stable bearing-only
// navigation", JFR 2010): steering by it alone converges onto a taught path. The navigator uses
// it to turn the GNM's waypoints toward the subgoal when the model's own steering is weak; it
// sees only camera images.
class VisualBearing {
 public:
  explicit VisualBearing(const CameraConfig& camera, int min_matches = 12);

  // nullopt when too few features match (a textureless view, or an unrelated image).
  std::optional<BearingEstimate> estimate(const cv::Mat& current_bgr,
                                          const cv::Mat& target_bgr) const;
  std::optional<BearingEstimate> estimate(const ImageFeatures& current,
                                          const ImageFeatures& target) const;

  const FeatureMatcher& matcher() const { return matcher_; }

 private:
  FeatureMatcher matcher_;
  int min_matches_;
};

}  // namespace gnm
