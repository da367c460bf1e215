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

std::map<int, Pose2> traversalAlignment(const TopoMap& map) {
  // Posed edges between traversals, as (traversal, traversal, frame of the second in the first).
  std::multimap<int, std::pair<int, Pose2>> joins;
  for (const auto& [key, e] : map.edges()) {
    const MapNode& a = map.node(e.from);
    const MapNode& b = map.node(e.to);
    if (!e.pose || a.traversal == b.traversal || !a.odometry || !b.odometry) continue;
    // b's odometry frame in a's: a's node pose, the link, then back along b's odometry.
    joins.emplace(a.traversal,
                  std::make_pair(b.traversal, *a.odometry * e.pose->to_in_from * b.odometry->inverse()));
  }
  std::map<int, Pose2> frame;
  for (int root : map.traversals()) {
    if (frame.count(root)) continue;
    std::vector<int> queue = {root};
    bool joined = false;
    frame[root] = Pose2();
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const int t = queue[q];
      const auto [lo, hi] = joins.equal_range(t);
      for (auto it = lo; it != hi; ++it) {
        const auto& [other, other_in_t] = it->second;
        if (frame.count(other)) continue;
        frame[other] = frame[t] * other_in_t;
        queue.push_back(other);
        joined = true;
      }
    }
    if (!joined) frame.erase(root);
  }
  return frame;
}

}  // namespace gnm
