#pragma once

#include <map>
#include <memory>

#include "mapping/link_poses.h"
#include "mapping/node_images.h"
#include "policy/feature_matcher.h"
#include "policy/parallax_pose.h"
#include "robots/robot_config.h"

namespace gnm {

// LinkPoseEstimator by parallax (ParallaxPose): the corners one node's image shares with its
// neighbour in its own traversal are triangulated over that traversal's recorded odometry, and
// the other node's camera is found against them; where that fails, the same the other way
// round (and inverted). The scale is each traversal's odometry, so no model distance enters.
// Both traversals need a known camera of the same model, field of view and size (one matcher
// sees both images); otherwise, and where the images share too few corners, nothing is said.
class ParallaxLinkPose : public LinkPoseEstimator {
 public:
  // `cameras`: each traversal's camera (traversalCameras()); traversals not listed get no pose.
  ParallaxLinkPose(NodeImages& images, std::map<int, CameraConfig> cameras,
                   ParallaxPoseOptions options = {});
  ~ParallaxLinkPose() override;

  std::optional<EdgePose> estimate(const TopoMap& map, NodeId from, NodeId to) override;

 private:
  // `to`'s robot in `from`'s frame with `from`'s traversal as the structure, or nullopt.
  std::optional<EdgePose> oneWay(const TopoMap& map, NodeId from, NodeId to);

  NodeImages& images_;
  std::map<int, CameraConfig> cameras_;
  ParallaxPoseOptions options_;
  std::map<int, std::unique_ptr<FeatureMatcher>> matchers_;  // by traversal
  // Answers so far, by (from, to): the place check and poseLinks() ask for the same pairs, and
  // a map's images do not change while it is linked.
  std::map<std::pair<NodeId, NodeId>, std::optional<EdgePose>> answers_;
};

}  // namespace gnm
