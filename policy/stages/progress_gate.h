#pragma once

#include <optional>
#include <vector>

#include "mapping/localizer.h"
#include "mapping/topo_map.h"

namespace gnm {

struct ProgressGateOptions {
  double slack = 0.5;  // m; 0 turns the gate off (the authors' recipe has nothing like it)
};

// Stage "gate" of the navigator: temporal consistency from odometry (never ground truth).
// Along the planned path the localiser's estimate may run ahead of where it was last anchored by
// at most the odometry distance driven since plus `slack` metres (path lengths from the nodes'
// recorded odometry, links counting 0). The model alone lets the estimate jump several nodes
// ahead, and a subgoal far ahead cuts corners. An estimate behind the anchor, or the first on a
// path, anchors it.
class ProgressGate {
 public:
  using Options = ProgressGateOptions;
  explicit ProgressGate(Options options = {}) : options_(options) {}

  // A new path: its arc lengths (metres to each node) from the nodes' recorded odometry.
  void setPath(const TopoMap& map, const std::vector<NodeId>& path);
  void drove(double metres) { driven_ += metres; }
  // Holds an estimate that ran too far ahead back to the best scored path node within reach
  // (or the farthest one within reach): changes loc.node and loc.distance, true when it did.
  bool hold(Localization& loc);
  // Metres along the path to its k-th node.
  const std::vector<double>& arcs() const { return arc_; }

 private:
  Options options_;
  std::vector<NodeId> path_;
  std::vector<double> arc_;
  std::optional<double> anchor_;
  double driven_ = 0;
};

}  // namespace gnm
