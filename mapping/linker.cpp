#include "mapping/linker.h"

#include <cmath>
#include <cstdlib>
#include <map>
#include <set>
#include <stdexcept>
#include <unordered_map>

#include "mapping/node_context.h"

namespace gnm {
namespace {

// A view-vouched link is left out where the model links the same two traversals within this
// many nodes along either one.
constexpr std::size_t kModelLinkHops = 2;

struct CellKey {
  long long x, y;
  bool operator==(const CellKey& o) const { return x == o.x && y == o.y; }
};
struct CellHash {
  std::size_t operator()(const CellKey& k) const {
    return std::hash<long long>()(k.x * 73856093LL ^ k.y * 19349663LL);
  }
};

}  // namespace

Linker::Linker(DistanceModel& model, NodeImages& images, LinkerOptions options, PlaceCheck* place)
    : model_(model), images_(images), options_(options), place_(place) {
  if (!(options_.threshold > 0)) throw std::invalid_argument("Linker: threshold must be > 0");
  if (options_.batch == 0) throw std::invalid_argument("Linker: batch must be >= 1");
}

std::vector<std::pair<NodeId, NodeId>> Linker::candidates(const TopoMap& map,
                                                          NodeEmbeddings& embeddings) {
  auto chained = [&](NodeId a, NodeId b) {
    const MapNode& na = map.node(a);
    const MapNode& nb = map.node(b);
    return na.traversal == nb.traversal &&
           std::abs(na.time - nb.time) < options_.min_revisit_seconds;
  };
  std::set<std::pair<NodeId, NodeId>> pairs;
  auto add = [&](NodeId a, NodeId b) {
    if (a == b || chained(a, b)) return;
    pairs.insert({std::min(a, b), std::max(a, b)});
  };
  // 1. Observation similarity over the whole map.
  if (options_.top_k > 0) {
    for (const auto& [id, near] : embeddings.allNearest(options_.top_k, chained))
      for (NodeId other : near) add(id, other);
  }
  // 2. Odometry neighbourhood within each traversal (a grid of radius-sized cells); odometry of
  //    different traversals is in different frames, so never across.
  const double r = options_.odometry_radius;
  if (r > 0) {
    for (int t : map.traversals()) {
      const std::vector<NodeId> order = map.traversalNodes(t);
      std::unordered_map<CellKey, std::vector<NodeId>, CellHash> grid;
      auto cellOf = [r](const Pose2& p) {
        return CellKey{static_cast<long long>(std::floor(p.x() / r)),
                       static_cast<long long>(std::floor(p.y() / r))};
      };
      for (NodeId id : order)
        if (const auto& odo = map.node(id).odometry) grid[cellOf(*odo)].push_back(id);
      for (NodeId id : order) {
        const auto& odo = map.node(id).odometry;
        if (!odo) continue;
        const CellKey c = cellOf(*odo);
        for (long long dx = -1; dx <= 1; ++dx)
          for (long long dy = -1; dy <= 1; ++dy) {
            const auto it = grid.find({c.x + dx, c.y + dy});
            if (it == grid.end()) continue;
            for (NodeId other : it->second)
              if (other > id && odo->distanceTo(*map.node(other).odometry) <= r) add(id, other);
          }
      }
    }
  }
  return {pairs.begin(), pairs.end()};
}

LinkReport Linker::link(TopoMap& map, NodeEmbeddings& embeddings, const Progress& progress) {
  LinkReport report;
  if (options_.top_k > 0) {
    report.embeddings_computed = embeddings.computeAll([&](std::size_t done, std::size_t total) {
      if (progress) progress("embeddings", done, total);
    });
  }
  const auto pairs = candidates(map, embeddings);
  report.candidate_pairs = pairs.size();
  // Both directions of each pair, grouped by the "from" node so one context serves a batch.
  std::map<NodeId, std::vector<NodeId>> goals;
  for (const auto& [a, b] : pairs) {
    if (!map.hasEdge(a, b)) goals[a].push_back(b);
    if (!map.hasEdge(b, a)) goals[b].push_back(a);
  }
  // With a place check, a wider net across traversals, where the check goes first and the model
  // only prices what it vouched for.
  if (place_ && options_.place_top_k > 0) {
    const std::set<std::pair<NodeId, NodeId>> proposed(pairs.begin(), pairs.end());
    auto same_traversal = [&](NodeId a, NodeId b) {
      return map.node(a).traversal == map.node(b).traversal;
    };
    std::set<std::pair<NodeId, NodeId>> wide;
    for (const auto& [id, near] : embeddings.allNearest(options_.place_top_k, same_traversal))
      for (NodeId other : near) wide.insert({std::min(id, other), std::max(id, other)});
    for (const auto& [a, b] : wide) {
      if (proposed.count({a, b})) continue;
      ++report.candidate_pairs;
      for (const auto& [from, to] : {std::make_pair(a, b), std::make_pair(b, a)}) {
        if (map.hasEdge(from, to)) continue;
        const MapNode& f = map.node(from);
        const MapNode& t = map.node(to);
        ++report.place_checked;
        if (place_->samePlace(map, f, images_.get(f), t, images_.get(t))) goals[from].push_back(to);
      }
    }
  }
  std::size_t total = 0;
  for (const auto& [from, list] : goals) total += list.size();
  const std::string model_name = model_.name();
  const int length = model_.contextLength();
  struct Vouched {
    MapEdge edge;
    double score;
  };
  std::vector<Vouched> vouched;  // over the threshold, the PlaceCheck's yes
  for (const auto& [from, list] : goals) {
    const std::vector<cv::Mat> context = nodeContext(map, images_, from, length);
    for (std::size_t start = 0; start < list.size(); start += options_.batch) {
      const std::size_t end = std::min(list.size(), start + options_.batch);
      std::vector<cv::Mat> batch;
      for (std::size_t i = start; i < end; ++i) batch.push_back(images_.get(map.node(list[i])));
      const std::vector<float> d = model_.distances(context, batch);
      ++report.model_calls;
      if (d.size() != batch.size())
        throw std::runtime_error("model " + model_name + " returned " + std::to_string(d.size()) +
                                 " distances for " + std::to_string(batch.size()) + " goals");
      for (std::size_t i = start; i < end; ++i) {
        const double dist = d[i - start];
        ++report.scored;
        MapEdge e{from, list[i], std::max(0.0, dist), EdgeKind::kLinked, model_name};
        if (!(dist < options_.threshold)) {
          const MapNode& a = map.node(from);
          const MapNode& b = map.node(list[i]);
          if (!place_ || !std::isfinite(dist) || a.traversal == b.traversal) continue;
          ++report.place_checked;
          if (const auto score = place_->samePlace(map, a, images_.get(a), b, batch[i - start]))
            vouched.push_back({e, *score});
          continue;
        }
        if (map.addEdge(e)) report.added.push_back(e);
      }
      if (progress) progress("scoring", report.scored, total);
    }
  }
  // Of the vouched, corresponding nodes only: each node's best in the other traversal, where
  // that node's best back is it. Every node that merely sees the same place would make links
  // up to a metre along, which the planner takes as shortcuts.
  std::map<std::pair<NodeId, int>, std::pair<double, NodeId>> best;  // (node, traversal)
  auto offer = [&](NodeId node, int traversal, NodeId other, double score) {
    auto [it, fresh] = best.try_emplace({node, traversal}, score, other);
    if (!fresh && score > it->second.first) it->second = {score, other};
  };
  for (const Vouched& v : vouched) {
    offer(v.edge.from, map.node(v.edge.to).traversal, v.edge.to, v.score);
    offer(v.edge.to, map.node(v.edge.from).traversal, v.edge.from, v.score);
  }
  // And only where the model is silent in that direction: a node near which (kModelLinkHops
  // along its traversal) the model already leads to the other traversal (or is led to from it)
  // keeps the model's links alone. A link one way leaves the other way open: plans need both.
  std::map<NodeId, std::pair<int, std::size_t>> position;  // node: traversal, index along it
  for (int t : map.traversals()) {
    const auto order = map.traversalNodes(t);
    for (std::size_t k = 0; k < order.size(); ++k) position[order[k]] = {t, k};
  }
  // `out`: the model leads from near `node` to traversal `other`; else it leads from there to it.
  auto modelLinked = [&](NodeId node, int other, bool out) {
    const auto [t, k] = position.at(node);
    const auto order = map.traversalNodes(t);
    const std::size_t lo = k >= kModelLinkHops ? k - kModelLinkHops : 0;
    for (std::size_t j = lo; j < order.size() && j <= k + kModelLinkHops; ++j)
      for (const MapEdge* e : out ? map.outEdges(order[j]) : map.inEdges(order[j]))
        if (e->kind == EdgeKind::kLinked && map.node(out ? e->to : e->from).traversal == other)
          return true;
    return false;
  };
  std::vector<MapEdge> chosen;
  for (const Vouched& v : vouched) {
    const NodeId a = v.edge.from, b = v.edge.to;
    if (best.at({a, map.node(b).traversal}).second != b) continue;
    if (best.at({b, map.node(a).traversal}).second != a) continue;
    if (modelLinked(a, map.node(b).traversal, true) || modelLinked(b, map.node(a).traversal, false))
      continue;
    chosen.push_back(v.edge);
  }
  for (const MapEdge& e : chosen) {
    if (map.addEdge(e)) {
      report.added.push_back(e);
      ++report.by_place;
    }
  }
  return report;
}

}  // namespace gnm
