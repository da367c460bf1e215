#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "policy/feature_matcher.h"

namespace gnm {

struct ViewCheckOptions {
  // An image with fewer ORB features than this cannot be judged by geometry (a bare wall, the
  // dark): the caller falls back on the model alone.
  int min_features = 40;
  // Matches that must agree with one viewpoint for the two images to show the same place.
  int min_consistent = 15;
  // Of those, this many must lie off the horizon, where the scene's apparent size is measured.
  int min_scaled = 5;
  // A match agrees when its change of azimuth is within this of the common turn (rad) and its
  // change of elevation within this of the common scale (|log| of the ratio of the tangents).
  double azimuth_tolerance = 0.07;  // 4 degrees
  double log_scale_tolerance = 0.15;
  // The same place: the scene looks at most this much bigger or smaller (|log| of the scale,
  // 0.3: 1.35 times). A point h above the camera's height and Z metres away sits at elevation
  // atan(h / Z), so the ratio of the tangents is the ratio of the distances: 0.5 m nearer to
  // scenery 2-4 m away changes it by 13-29%, the far end of a room seen from its other end by
  // a factor of two or more.
  double max_log_scale = 0.3;
  // Elevations closer to the horizon than this carry no scale (rad, 3 degrees).
  double min_elevation = 0.05;
};

// What geometry says about two views: matched features, the turn between them, and how much
// bigger the scene looks now than in the target.
struct ViewComparison {
  int current_features = 0;
  int target_features = 0;
  int matches = 0;          // ratio-tested ORB matches
  int consistent = 0;       // of those, agreeing with one turn and one scale
  int scaled = 0;           // of the consistent, the ones off the horizon that measured the scale
  double yaw = 0.0;         // rad, + left: the turn that faces the target's heading
  double scale = 1.0;       // the scene's apparent size now over in the target (> 1: nearer now)
  bool textured = false;    // both images have enough features to judge
  bool same_place = false;  // textured, enough consistent matches, and the scale near 1
  std::string str() const;
};

// Whether the current frame is taken from (nearly) where a target image was: feature matches
// must agree on one turn in azimuth and one change of apparent size in elevation, and that size
// must be nearly unchanged. Matches alone are not enough: repeated wall textures and far
// scenery match from many metres away, but only from the same place do they also keep their
// elevations. Camera images only, never the simulator's pose.
class ViewCheck {
 public:
  explicit ViewCheck(const FeatureMatcher& matcher, ViewCheckOptions options = {});

  ViewComparison compare(const ImageFeatures& current, const ImageFeatures& target) const;
  ViewComparison compare(const cv::Mat& current_bgr, const cv::Mat& target_bgr) const;

  const ViewCheckOptions& options() const { return options_; }
  const FeatureMatcher& matcher() const { return matcher_; }

 private:
  const FeatureMatcher& matcher_;
  ViewCheckOptions options_;
};

}  // namespace gnm
