#include "policy/link_pose.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gnm {
namespace {

// The camera on its robot, in the plane: where the map's images were taken from.
Pose2 mountOf(const CameraConfig& c) {
  return Pose2(c.offset.x(), c.offset.y(), c.yaw_deg * std::numbers::pi / 180.0);
}

bool sameOptics(const CameraConfig& a, const CameraConfig& b) {
  return a.model == b.model && a.width == b.width && a.height == b.height &&
         std::abs(a.fov_deg - b.fov_deg) < 1e-6;
}

}  // namespace

ParallaxLinkPose::ParallaxLinkPose(NodeImages& images, std::map<int, CameraConfig> cameras,
                                   ParallaxPoseOptions options)
    : images_(images), cameras_(std::move(cameras)), options_(options) {}

ParallaxLinkPose::~ParallaxLinkPose() = default;

std::optional<EdgePose> ParallaxLinkPose::estimate(const TopoMap& map, NodeId from, NodeId to) {
  if (const auto it = answers_.find({from, to}); it != answers_.end()) return it->second;
  std::optional<EdgePose> pose = oneWay(map, from, to);
  if (!pose)
    if (const auto back = oneWay(map, to, from))
      pose = EdgePose{back->to_in_from.inverse(), back->sd_xy, back->sd_yaw};
  answers_[{from, to}] = pose;
  return pose;
}

std::optional<EdgePose> ParallaxLinkPose::oneWay(const TopoMap& map, NodeId from, NodeId to) {
  const MapNode& a = map.node(from);
  const MapNode& b = map.node(to);
  const auto ca = cameras_.find(a.traversal), cb = cameras_.find(b.traversal);
  if (ca == cameras_.end() || cb == cameras_.end() || !a.odometry) return std::nullopt;
  if (!sameOptics(ca->second, cb->second)) return std::nullopt;
  auto& matcher = matchers_[a.traversal];
  if (!matcher) matcher = std::make_unique<FeatureMatcher>(ca->second);
  const ParallaxPose parallax(*matcher, options_);
  const Pose2 mount_a = mountOf(ca->second), mount_b = mountOf(cb->second);
  // The second view: the next node of a's traversal, else the one before.
  const std::vector<NodeId> order = map.traversalNodes(a.traversal);
  const auto at = std::find(order.begin(), order.end(), from);
  std::vector<NodeId> partners;
  if (at != order.end() && at + 1 != order.end()) partners.push_back(*(at + 1));
  if (at != order.end() && at != order.begin()) partners.push_back(*(at - 1));
  const cv::Mat image_b = images_.get(b);
  for (NodeId p : partners) {
    const MapNode& second = map.node(p);
    if (!second.odometry) continue;
    const Pose2 second_in_a = (*a.odometry * mount_a).relative(*second.odometry * mount_a);
    const auto fix = parallax.estimate(image_b, images_.get(a), images_.get(second), second_in_a);
    if (!fix) continue;
    EdgePose pose;
    pose.to_in_from = mount_a * fix->camera * mount_b.inverse();
    pose.sd_xy = std::max(fix->lateral_sd, fix->along_sd);
    pose.sd_yaw = fix->yaw_sd;
    return pose;
  }
  return std::nullopt;
}

}  // namespace gnm
