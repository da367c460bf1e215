#pragma once

#include <optional>
#include <string>

#include "core/pose.h"
#include "mapping/map_node.h"

namespace gnm {

// How an edge came to be: recorded between consecutive nodes of a traversal, added by the
// linker (or the pruner's reconnection) from the model's prediction, or added by a person.
enum class EdgeKind { kTemporal, kLinked, kManual };

std::string toString(EdgeKind kind);
// Throws InputError for anything but "temporal", "linked" or "manual".
EdgeKind edgeKindFromString(const std::string& text);

// A directed edge: the predicted temporal distance (model steps) to drive from `from` to `to`.
// Distances are not symmetric, so each direction is its own edge. `model` names the model that
// scored it; empty when the distance is the elapsed steps of a recording or typed by a person.
// Where the `to` node's robot stood in the `from` node's robot frame (x forward, y left), with
// its uncertainty: what an edge between two traversals needs for the taught path to continue
// across it (within a traversal the recorded odometry relates the nodes). Estimated from the two
// images (policy/link_pose.h) when the edge is linked; absent where it is not known.
struct EdgePose {
  Pose2 to_in_from;
  double sd_xy = 0.0;   // m, of each of x and y
  double sd_yaw = 0.0;  // rad
};

struct MapEdge {
  NodeId from = 0;
  NodeId to = 0;
  double distance = 0.0;
  EdgeKind kind = EdgeKind::kTemporal;
  std::string model;
  std::optional<EdgePose> pose = std::nullopt;  // between traversals, where known (map format 2)
};

}  // namespace gnm
