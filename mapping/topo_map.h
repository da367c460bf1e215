#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "mapping/map_edge.h"
#include "mapping/map_node.h"

namespace gnm {

// The in-memory topological map: nodes (observations) and directed edges (predicted temporal
// distances). A plain value: copy it to snapshot (the editor's undo does). Lookups of ids and
// names that do not exist throw InputError naming what was asked for, because they come from
// people and files. MapStore reads and writes it.
class TopoMap {
 public:
  using EdgeKey = std::pair<NodeId, NodeId>;  // (from, to)

  // ---- nodes
  // Adds a node; its id must be new (use nextNodeId()), its name unique or empty.
  const MapNode& addNode(MapNode node);
  NodeId nextNodeId() const;
  bool hasNode(NodeId id) const { return nodes_.count(id) != 0; }
  const MapNode& node(NodeId id) const;
  // Removes the node and every edge touching it.
  void removeNode(NodeId id);
  const std::map<NodeId, MapNode>& nodes() const { return nodes_; }
  std::size_t nodeCount() const { return nodes_.size(); }

  // A node id ("42") or a node name; throws InputError when neither exists.
  NodeId resolve(const std::string& id_or_name) const;
  std::optional<NodeId> findByName(const std::string& name) const;
  // Names are unique, non-empty, not all digits (those read as ids) and free of whitespace.
  // An empty name clears it.
  void setName(NodeId id, const std::string& name);
  void addTag(NodeId id, const std::string& tag);
  void removeTag(NodeId id, const std::string& tag);
  void setOdometry(NodeId id, const std::optional<Pose2>& odometry);

  // ---- edges
  // Adds a directed edge between existing, distinct nodes; false (and nothing changes) when an
  // edge from->to already exists. Throws InputError for a missing node, a self loop, a negative
  // distance or a pose that is not finite (or has a negative standard deviation).
  bool addEdge(const MapEdge& edge);
  // Adds or replaces the edge from->to (its pose too: an edge without one loses the old one).
  void setEdge(const MapEdge& edge);
  bool hasEdge(NodeId from, NodeId to) const { return edges_.count({from, to}) != 0; }
  const MapEdge* findEdge(NodeId from, NodeId to) const;
  const MapEdge& edge(NodeId from, NodeId to) const;  // throws InputError when absent
  void removeEdge(NodeId from, NodeId to);            // throws InputError when absent
  std::vector<const MapEdge*> outEdges(NodeId id) const;
  std::vector<const MapEdge*> inEdges(NodeId id) const;
  const std::map<EdgeKey, MapEdge>& edges() const { return edges_; }
  std::size_t edgeCount() const { return edges_.size(); }

  // ---- traversals
  std::vector<int> traversals() const;
  // The nodes of one traversal in capture order (time, then id); empty for an unknown traversal.
  std::vector<NodeId> traversalNodes(int traversal) const;
  // The node captured just before `id` in its traversal, if any.
  std::optional<NodeId> previousInTraversal(NodeId id) const;
  int nextTraversal() const;

  // Weakly connected components (edges taken both ways), each sorted; largest first.
  std::vector<std::vector<NodeId>> components() const;

 private:
  MapNode& mutableNode(NodeId id);
  void checkName(const std::string& name, NodeId owner) const;

  std::map<NodeId, MapNode> nodes_;
  std::map<EdgeKey, MapEdge> edges_;
  std::set<EdgeKey> in_;  // (to, from)
  std::map<std::string, NodeId> names_;
  std::map<int, std::set<std::pair<double, NodeId>>> traversal_order_;
};

}  // namespace gnm
