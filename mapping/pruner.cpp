#include "mapping/pruner.h"

#include <map>
#include <stdexcept>

#include "mapping/node_context.h"

namespace gnm {

Pruner::Pruner(DistanceModel& model, NodeImages& images, PrunerOptions options)
    : model_(model), images_(images), options_(options) {
  if (!(options_.threshold > 0)) throw std::invalid_argument("Pruner: threshold must be > 0");
}

PruneReport Pruner::prune(TopoMap& map, const Progress& progress) {
  PruneReport report;
  const TopoMap original = map;  // contexts come from the unpruned traversals
  const int length = model_.contextLength();
  const std::string model_name = model_.name();
  std::map<NodeId, std::vector<cv::Mat>> contexts;
  auto contextOf = [&](NodeId id) -> const std::vector<cv::Mat>& {
    auto it = contexts.find(id);
    if (it == contexts.end())
      it = contexts.emplace(id, nodeContext(original, images_, id, length)).first;
    return it->second;
  };

  std::vector<NodeId> visit;
  for (int t : original.traversals())
    for (NodeId id : original.traversalNodes(t)) visit.push_back(id);
  std::size_t done = 0;
  for (NodeId v : visit) {
    if (progress) progress(++done, visit.size());
    const std::vector<const MapEdge*> in = map.inEdges(v);
    const std::vector<const MapEdge*> out = map.outEdges(v);
    if (in.empty() || out.empty()) continue;
    if (!map.node(v).name.empty()) {
      report.kept_named.push_back(v);
      continue;
    }
    if (in.size() * out.size() > options_.max_pairs) {
      ++report.kept_junctions;
      continue;
    }
    // Score every predecessor -> successor pair through v.
    struct Bypass {
      NodeId from, to;
      double distance;
      bool temporal;
    };
    std::vector<Bypass> bypasses;
    bool redundant = true;
    for (const MapEdge* e_in : in) {
      std::vector<NodeId> targets;
      std::vector<cv::Mat> goals;
      for (const MapEdge* e_out : out) {
        if (e_out->to == e_in->from) continue;
        targets.push_back(e_out->to);
        goals.push_back(images_.get(original.node(e_out->to)));
      }
      if (goals.empty()) continue;
      const std::vector<float> d = model_.distances(contextOf(e_in->from), goals);
      ++report.model_calls;
      if (d.size() != goals.size())
        throw std::runtime_error("model " + model_name + " returned " + std::to_string(d.size()) +
                                 " distances for " + std::to_string(goals.size()) + " goals");
      for (std::size_t i = 0; i < targets.size(); ++i) {
        if (!(d[i] <= options_.threshold)) {
          redundant = false;
          break;
        }
        const MapEdge& e_out = map.edge(v, targets[i]);
        const bool temporal = e_in->kind == EdgeKind::kTemporal &&
                              e_out.kind == EdgeKind::kTemporal &&
                              map.node(e_in->from).traversal == map.node(targets[i]).traversal;
        bypasses.push_back({e_in->from, targets[i], std::max(0.0, double(d[i])), temporal});
      }
      if (!redundant) break;
    }
    if (!redundant || bypasses.empty()) continue;
    map.removeNode(v);
    report.removed.push_back(v);
    for (const Bypass& b : bypasses) {
      MapEdge e{b.from, b.to, b.distance, b.temporal ? EdgeKind::kTemporal : EdgeKind::kLinked,
                model_name};
      if (map.addEdge(e)) report.added.push_back(e);
    }
  }
  return report;
}

}  // namespace gnm
