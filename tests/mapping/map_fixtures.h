#pragma once

// Builds small in-memory maps of fake places (see fake_distance_model.h) for the unit tests.
#include <string>
#include <vector>

#include "mapping/node_images.h"
#include "mapping/topo_map.h"
#include "tests/mapping/fake_distance_model.h"

namespace gnm::test {

struct FakeMap {
  TopoMap map;
  NodeImages images;
  std::vector<std::vector<NodeId>> traversals;

  // A traversal through `places`, one node each, chained by temporal edges whose distance is the
  // grid steps between them; odometry = the place in metres (1 grid unit = 1 m).
  std::vector<NodeId> addTraversal(const std::vector<Place>& places) {
    const int t = map.nextTraversal();
    std::vector<NodeId> ids;
    for (std::size_t i = 0; i < places.size(); ++i) {
      MapNode n;
      n.id = map.nextNodeId();
      n.image = "images/" + std::to_string(n.id) + ".png";
      const double yaw = places[i].heading * 1.5707963267948966;
      n.odometry = Pose2(places[i].x, places[i].y, yaw);
      n.time = static_cast<double>(i);
      n.traversal = t;
      map.addNode(n);
      images.put(n, placeImage(places[i]));
      if (!ids.empty()) {
        const float d = FakeDistanceModel::distance(places[i - 1], places[i]);
        map.addEdge({ids.back(), n.id, d, EdgeKind::kTemporal, ""});
      }
      ids.push_back(n.id);
    }
    traversals.push_back(ids);
    return ids;
  }
};

// Places along a straight line from (x0, y) heading east, `n` of them, `step` apart.
inline std::vector<Place> eastward(int x0, int y, int n, int step = 1) {
  std::vector<Place> out;
  for (int i = 0; i < n; ++i) out.push_back({x0 + i * step, y, 0});
  return out;
}

inline std::vector<Place> northward(int x, int y0, int n, int step = 1) {
  std::vector<Place> out;
  for (int i = 0; i < n; ++i) out.push_back({x, y0 + i * step, 1});
  return out;
}

}  // namespace gnm::test
