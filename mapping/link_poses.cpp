#include "mapping/link_poses.h"

#include <set>
#include <utility>
#include <vector>

namespace gnm {

LinkPoseReport poseLinks(TopoMap& map, LinkPoseEstimator& estimator, bool redo) {
  LinkPoseReport report;
  std::set<std::pair<NodeId, NodeId>> pairs;  // unordered (a < b), across traversals
  for (const auto& [key, e] : map.edges()) {
    if (map.node(e.from).traversal == map.node(e.to).traversal) continue;
    if (e.pose && !redo) continue;
    pairs.emplace(std::min(e.from, e.to), std::max(e.from, e.to));
  }
  for (const auto& [a, b] : pairs) {
    ++report.asked;
    const auto pose = estimator.estimate(map, a, b);
    if (!pose) {
      ++report.unknown;
      continue;
    }
    ++report.posed;
    const EdgePose back{pose->to_in_from.inverse(), pose->sd_xy, pose->sd_yaw};
    for (const auto& [from, to, p] : {std::tuple{a, b, *pose}, std::tuple{b, a, back}}) {
      const MapEdge* e = map.findEdge(from, to);
      if (!e || (e->pose && !redo)) continue;
      MapEdge posed = *e;
      posed.pose = p;
      map.setEdge(posed);
    }
  }
  return report;
}

}  // namespace gnm
