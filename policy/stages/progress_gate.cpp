#include "policy/stages/progress_gate.h"

#include <algorithm>

namespace gnm {

void ProgressGate::setPath(const TopoMap& map, const std::vector<NodeId>& path) {
  path_ = path;
  arc_.assign(path_.size(), 0.0);
  for (std::size_t k = 1; k < path_.size(); ++k) {
    const MapNode& a = map.node(path_[k - 1]);
    const MapNode& b = map.node(path_[k]);
    const bool same = a.traversal == b.traversal && a.odometry && b.odometry;
    arc_[k] =
        arc_[k - 1] + (same ? (b.odometry->translation() - a.odometry->translation()).norm() : 0.0);
  }
  anchor_.reset();
  driven_ = 0;
}

bool ProgressGate::hold(Localization& loc) {
  if (options_.slack <= 0 || !loc.node || path_.empty()) return false;
  auto indexOf = [&](NodeId id) -> std::optional<std::size_t> {
    const auto it = std::find(path_.begin(), path_.end(), id);
    if (it == path_.end()) return std::nullopt;
    return static_cast<std::size_t>(it - path_.begin());
  };
  const auto i = indexOf(*loc.node);
  if (!i) return false;  // off the path: the caller replans from there
  const double arc = arc_[*i];
  if (!anchor_ || arc <= *anchor_) {
    anchor_ = arc;
    driven_ = 0;
    return false;
  }
  const double allowed = *anchor_ + driven_ + options_.slack;
  if (arc <= allowed) return false;
  std::optional<NodeId> best;
  double best_d = 0;
  for (const auto& [id, d] : loc.scores) {
    const auto k = indexOf(id);
    if (!k || arc_[*k] > allowed) continue;
    if (!best || d < best_d) {
      best = id;
      best_d = d;
    }
  }
  if (!best) {
    std::size_t k = *i;
    while (k > 0 && arc_[k] > allowed) --k;
    best = path_[k];
    best_d = loc.distance;
  }
  loc.node = best;
  loc.distance = best_d;
  return true;
}

}  // namespace gnm
