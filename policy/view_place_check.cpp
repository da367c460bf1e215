#include "policy/view_place_check.h"

#include <cmath>

#include "robots/robot_catalog.h"

namespace gnm {

ViewLinkOptions::ViewLinkOptions() {
  views.min_consistent = 25;
  views.max_log_scale = 0.1;
}

ViewPlaceCheck::ViewPlaceCheck(std::map<int, CameraConfig> cameras, ViewLinkOptions options,
                               LinkPoseEstimator* poses)
    : options_(options), poses_(poses) {
  for (const auto& [traversal, camera] : cameras)
    matchers_.emplace(traversal, std::make_unique<FeatureMatcher>(camera));
  // Descriptors match whatever camera took them; the directions come with the features.
  if (!matchers_.empty())
    views_ = std::make_unique<ViewCheck>(*matchers_.begin()->second, options_.views);
}

const ImageFeatures* ViewPlaceCheck::features(const MapNode& node, const cv::Mat& image) {
  if (const auto it = cache_.find(node.id); it != cache_.end()) return &it->second;
  const auto m = matchers_.find(node.traversal);
  if (m == matchers_.end() || image.empty()) return nullptr;
  return &cache_.emplace(node.id, m->second->detect(image)).first->second;
}

std::optional<double> ViewPlaceCheck::samePlace(const TopoMap& map, const MapNode& from,
                                                const cv::Mat& from_image, const MapNode& to,
                                                const cv::Mat& to_image) {
  const ImageFeatures* a = features(from, from_image);
  const ImageFeatures* b = features(to, to_image);
  if (!a || !b || !views_) return std::nullopt;
  const ViewComparison v = views_->compare(*a, *b);
  if (v.same_place && std::abs(v.yaw) <= options_.max_turn) return v.consistent;
  // One view (enough matches agree on one turn and one scale) from another distance or
  // heading: the same place where the two poses can be measured and are near.
  if (!poses_ || !v.textured || v.matches < options_.min_posed_matches ||
      v.consistent < options_.min_posed_consistent)
    return std::nullopt;
  const auto pose = poses_->estimate(map, from.id, to.id);
  if (!pose || pose->to_in_from.translation().norm() > options_.max_posed_offset ||
      std::abs(pose->to_in_from.yaw()) > options_.max_posed_turn)
    return std::nullopt;
  return v.consistent;
}

std::map<int, CameraConfig> traversalCameras(const MapStore& store) {
  std::map<int, CameraConfig> out;
  const RobotCatalog catalog;
  for (const TraversalInfo& t : store.traversals()) {
    try {
      out.emplace(t.id, catalog.load(t.robot).camera);
    } catch (const std::exception&) {
      // An imported traversal, or a robot file not on this machine: no geometry for it.
    }
  }
  return out;
}

}  // namespace gnm
