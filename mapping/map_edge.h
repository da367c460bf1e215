#pragma once

#include <string>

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
struct MapEdge {
  NodeId from = 0;
  NodeId to = 0;
  double distance = 0.0;
  EdgeKind kind = EdgeKind::kTemporal;
  std::string model;
};

}  // namespace gnm
