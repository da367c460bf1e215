#pragma once

#include <map>
#include <memory>

#include "mapping/link_poses.h"
#include "mapping/linker.h"
#include "mapping/map_store.h"
#include "policy/view_check.h"

namespace gnm {

// The geometry a link must pass: stricter than a goal photo's (a wrong link sends every plan
// through it), nearly the same heading and the same apparent size (within 10%): where the two
// nodes are one pose. Or, with a LinkPoseEstimator, one view seen from two poses it can measure
// (a robot that passed the place nearer or farther, at another speed): within max_posed_offset
// and max_posed_turn of each other, the taught path continuing across through that pose.
struct ViewLinkOptions {
  ViewLinkOptions();
  ViewCheckOptions views;
  double max_turn = 0.09;          // rad (5 degrees)
  double max_posed_offset = 1.5;   // m
  double max_posed_turn = 0.35;    // rad (20 degrees)
  // The pose is measured only between views with this many ratio-tested matches, this many of
  // them agreeing on one turn and scale (a cheap first look: most candidate pairs are other
  // places, and half a metre changes the scale enough to split the agreement).
  int min_posed_matches = 30;
  int min_posed_consistent = 8;
};

// PlaceCheck by ViewCheck: two nodes of different traversals show the same place when their
// images share one view, each image's features taken through the camera of the robot that
// recorded it.
class ViewPlaceCheck : public PlaceCheck {
 public:
  // `cameras`: each traversal's camera; nodes of a traversal not listed are never vouched for.
  // `poses`: optional, not owned; measures the pose between views of one place from two poses.
  explicit ViewPlaceCheck(std::map<int, CameraConfig> cameras, ViewLinkOptions options = {},
                          LinkPoseEstimator* poses = nullptr);

  // The consistent matches' count, when the views are the same place.
  std::optional<double> samePlace(const TopoMap& map, const MapNode& from,
                                  const cv::Mat& from_image, const MapNode& to,
                                  const cv::Mat& to_image) override;

 private:
  const ImageFeatures* features(const MapNode& node, const cv::Mat& image);

  ViewLinkOptions options_;
  LinkPoseEstimator* poses_;
  std::map<int, std::unique_ptr<FeatureMatcher>> matchers_;  // by traversal
  std::unique_ptr<ViewCheck> views_;
  std::map<NodeId, ImageFeatures> cache_;
};

// The cameras of a map's traversals, from their robots' files; traversals whose robot is not
// known here are left out.
std::map<int, CameraConfig> traversalCameras(const MapStore& store);

}  // namespace gnm
