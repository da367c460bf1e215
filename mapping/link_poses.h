#pragma once

#include <cstddef>
#include <map>
#include <optional>

#include "mapping/map_edge.h"
#include "mapping/topo_map.h"

namespace gnm {

// Where the other node of an edge between two traversals stood, from the nodes' images
// (policy/link_pose.h implements it with the parallax machinery); a second opinion the model's
// temporal distance cannot give. Within a traversal the recorded odometry relates the nodes.
class LinkPoseEstimator {
 public:
  virtual ~LinkPoseEstimator() = default;
  // `to` seen from `from` (their robots' frames); nullopt when the images do not tell.
  virtual std::optional<EdgePose> estimate(const TopoMap& map, NodeId from, NodeId to) = 0;
};

struct LinkPoseReport {
  std::size_t asked = 0;     // node pairs between traversals without a pose
  std::size_t posed = 0;     // of those, the pairs given one (each direction of the pair)
  std::size_t unknown = 0;   // pairs the images did not tell
};

// Gives every edge between nodes of different traversals that has no pose one, where the
// estimator can: a pair's two directions get one estimate and its inverse (with the same
// uncertainty), so that the taught path crosses a link the same way in both. Edges that have a
// pose keep it (a person's or an earlier run's); with `redo`, every such edge is estimated again.
LinkPoseReport poseLinks(TopoMap& map, LinkPoseEstimator& estimator, bool redo = false);

// Each traversal's odometry frame in one common frame, joined through the posed edges between
// traversals (breadth first from the lowest traversal id of each group): odometry o of a node of
// traversal t is at alignment[t] * o. Traversals no posed edge reaches (or without odometry at
// the edge's nodes) are left out: their odometry stands alone.
std::map<int, Pose2> traversalAlignment(const TopoMap& map);

}  // namespace gnm
