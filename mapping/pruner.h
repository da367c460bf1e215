#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "mapping/distance_model.h"
#include "mapping/map_edge.h"
#include "mapping/node_images.h"
#include "mapping/topo_map.h"

namespace gnm {

struct PrunerOptions {
  // A node is redundant when the model predicts every one of its predecessors reaches every one
  // of its successors within this many steps: the robot can go straight past it.
  static constexpr double kDefaultThreshold = 4.0;  // the authors' node spacing: 1 s at 4 Hz
  double threshold = kDefaultThreshold;
  // Nodes with more predecessor x successor pairs than this are junctions (where links meet):
  // kept without scoring, so pruning a linked map stays linear. Prune before linking.
  std::size_t max_pairs = 16;
};

struct PruneReport {
  std::vector<NodeId> removed;
  std::vector<MapEdge> added;      // reconnections
  std::vector<NodeId> kept_named;  // named nodes between others: never scored, never dropped
  std::size_t kept_junctions = 0;  // more than max_pairs pairs to score: kept unscored
  std::size_t model_calls = 0;
};

// Drops nodes the model says are redundant and reconnects their neighbours.
//
// Nodes are visited traversal by traversal in capture order. A node v with predecessors P and
// successors S (both non-empty) is redundant when d(p -> s) <= threshold for every p in P and s in
// S (p != s), scored from p's context (nodeContext(), taken from the map as it was before pruning,
// where the context frames are densest). Removing v then adds p -> s for every pair that lacks an
// edge (distance d(p -> s), kind temporal when v's two edges were temporal and p, s share a
// traversal, else linked), so everything reachable through v stays reachable and the graph stays
// connected. Named nodes are never dropped (nor scored); nodes with no predecessor or no
// successor (the ends of a traversal) and junctions (over max_pairs pairs) are kept.
class Pruner {
 public:
  using Progress = std::function<void(std::size_t done, std::size_t total)>;

  Pruner(DistanceModel& model, NodeImages& images, PrunerOptions options = {});
  PruneReport prune(TopoMap& map, const Progress& progress = {});

 private:
  DistanceModel& model_;
  NodeImages& images_;
  PrunerOptions options_;
};

}  // namespace gnm
