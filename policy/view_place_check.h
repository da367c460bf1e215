#pragma once

#include <map>
#include <memory>

#include "mapping/linker.h"
#include "mapping/map_store.h"
#include "policy/view_check.h"

namespace gnm {

// The geometry a link must pass: stricter than a goal photo's (a wrong link sends every plan
// through it), nearly the same heading and the same apparent size (within 10%), since the
// navigator continues its taught path across a link as if both nodes were one pose.
struct ViewLinkOptions {
  ViewLinkOptions();
  ViewCheckOptions views;
  double max_turn = 0.09;  // rad (5 degrees)
};

// PlaceCheck by ViewCheck: two nodes of different traversals show the same place when their
// images share one view, each image's features taken through the camera of the robot that
// recorded it.
class ViewPlaceCheck : public PlaceCheck {
 public:
  // `cameras`: each traversal's camera; nodes of a traversal not listed are never vouched for.
  explicit ViewPlaceCheck(std::map<int, CameraConfig> cameras, ViewLinkOptions options = {});

  // The consistent matches' count, when the views are the same place.
  std::optional<double> samePlace(const MapNode& from, const cv::Mat& from_image, const MapNode& to,
                                  const cv::Mat& to_image) override;

 private:
  const ImageFeatures* features(const MapNode& node, const cv::Mat& image);

  ViewLinkOptions options_;
  std::map<int, std::unique_ptr<FeatureMatcher>> matchers_;  // by traversal
  std::unique_ptr<ViewCheck> views_;
  std::map<NodeId, ImageFeatures> cache_;
};

// The cameras of a map's traversals, from their robots' files; traversals whose robot is not
// known here are left out.
std::map<int, CameraConfig> traversalCameras(const MapStore& store);

}  // namespace gnm
