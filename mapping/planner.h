#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "mapping/map_edge.h"
#include "mapping/topo_map.h"

namespace ompl::base {
class PlannerData;
}

namespace gnm {

// A route through the map: the nodes in order (from first, to last), the edges taken and the
// total predicted distance (model steps).
struct PlannedPath {
  std::vector<NodeId> nodes;
  std::vector<MapEdge> edges;
  double cost = 0.0;
};

// Shortest paths over the map's directed edges, weighted by predicted distance.
//
// The graph lives in an OMPL PlannerData: one vertex per node whose state is the node's SE(2)
// odometry pose (the origin where a node has none), one directed edge per map edge with an
// ompl::base::Cost weight. Dijkstra runs over PlannerData::toBoostGraph() with Cost-aware
// compare (value <) and combine (value +), stopping once the goal is settled. PlannerData
// renumbers vertices after a removal; the planner keeps the node id <-> vertex index mapping.
// Build once (O(V log V + E)), then plan many times; edits keep the graph in step with the map.
class Planner {
 public:
  explicit Planner(const TopoMap& map);
  ~Planner();
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  // nullopt when `to` cannot be reached from `from`; InputError for an unknown node.
  std::optional<PlannedPath> plan(NodeId from, NodeId to) const;
  // Predicted distance from `from` to every reachable node (a full Dijkstra).
  std::vector<std::pair<NodeId, double>> distancesFrom(NodeId from) const;

  // Keep the planning graph in step with map edits (or block an edge that failed on the robot by
  // raising its cost).
  void addNode(const MapNode& node);
  void removeNode(NodeId id);
  void setEdge(const MapEdge& edge);  // adds or re-weights
  void removeEdge(NodeId from, NodeId to);

  std::size_t vertexCount() const;
  std::size_t edgeCount() const;
  // The PlannerData vertex index of a node, and back.
  unsigned int vertexIndex(NodeId id) const;
  NodeId nodeAt(unsigned int index) const;
  const ompl::base::PlannerData& plannerData() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gnm
