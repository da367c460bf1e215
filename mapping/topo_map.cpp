#include "mapping/topo_map.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/errors.h"

namespace gnm {
namespace {

bool allDigits(const std::string& s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

bool hasSpace(const std::string& s) {
  return std::any_of(s.begin(), s.end(), [](unsigned char c) { return std::isspace(c); });
}

// A pose the map can keep: finite numbers (the database would store a NaN as NULL) and
// standard deviations >= 0.
void checkEdgePose(const MapEdge& edge) {
  if (!edge.pose) return;
  const EdgePose& p = *edge.pose;
  if (!std::isfinite(p.to_in_from.x()) || !std::isfinite(p.to_in_from.y()) ||
      !std::isfinite(p.to_in_from.yaw()) || !(p.sd_xy >= 0.0 && std::isfinite(p.sd_xy)) ||
      !(p.sd_yaw >= 0.0 && std::isfinite(p.sd_yaw)))
    throw InputError("edge " + std::to_string(edge.from) + " -> " + std::to_string(edge.to) +
                     ": the pose must be finite numbers with standard deviations >= 0");
}

}  // namespace

bool MapNode::hasTag(const std::string& tag) const {
  return std::find(tags.begin(), tags.end(), tag) != tags.end();
}

std::string toString(EdgeKind kind) {
  switch (kind) {
    case EdgeKind::kTemporal:
      return "temporal";
    case EdgeKind::kLinked:
      return "linked";
    case EdgeKind::kManual:
      return "manual";
  }
  return "temporal";
}

EdgeKind edgeKindFromString(const std::string& text) {
  if (text == "temporal") return EdgeKind::kTemporal;
  if (text == "linked") return EdgeKind::kLinked;
  if (text == "manual") return EdgeKind::kManual;
  throw InputError("edge kind '" + text + "': expected temporal, linked or manual");
}

const MapNode& TopoMap::addNode(MapNode node) {
  if (nodes_.count(node.id))
    throw InputError("node " + std::to_string(node.id) + " already exists");
  if (node.id < 0) throw InputError("node id " + std::to_string(node.id) + ": expected >= 0");
  if (!node.name.empty()) checkName(node.name, node.id);
  std::vector<std::string> tags;
  for (const auto& t : node.tags)
    if (std::find(tags.begin(), tags.end(), t) == tags.end()) tags.push_back(t);
  node.tags = std::move(tags);
  const NodeId id = node.id;
  if (!node.name.empty()) names_[node.name] = id;
  traversal_order_[node.traversal].insert({node.time, id});
  return nodes_.emplace(id, std::move(node)).first->second;
}

NodeId TopoMap::nextNodeId() const { return nodes_.empty() ? 0 : nodes_.rbegin()->first + 1; }

const MapNode& TopoMap::node(NodeId id) const {
  const auto it = nodes_.find(id);
  if (it == nodes_.end()) {
    std::string range = nodes_.empty() ? "the map is empty"
                                       : "ids run " + std::to_string(nodes_.begin()->first) + ".." +
                                             std::to_string(nodes_.rbegin()->first);
    throw InputError("no node " + std::to_string(id) + " in the map (" + range + ")");
  }
  return it->second;
}

MapNode& TopoMap::mutableNode(NodeId id) {
  node(id);  // throws with the message
  return nodes_.find(id)->second;
}

void TopoMap::removeNode(NodeId id) {
  const MapNode& n = node(id);
  for (const MapEdge* e : outEdges(id)) in_.erase({e->to, e->from});
  edges_.erase(edges_.lower_bound({id, std::numeric_limits<NodeId>::min()}),
               edges_.upper_bound({id, std::numeric_limits<NodeId>::max()}));
  const auto in_begin = in_.lower_bound({id, std::numeric_limits<NodeId>::min()});
  const auto in_end = in_.upper_bound({id, std::numeric_limits<NodeId>::max()});
  for (auto it = in_begin; it != in_end; ++it) edges_.erase({it->second, id});
  in_.erase(in_begin, in_end);
  if (!n.name.empty()) names_.erase(n.name);
  auto& order = traversal_order_[n.traversal];
  order.erase({n.time, id});
  if (order.empty()) traversal_order_.erase(n.traversal);
  nodes_.erase(id);
}

std::optional<NodeId> TopoMap::findByName(const std::string& name) const {
  const auto it = names_.find(name);
  if (it == names_.end()) return std::nullopt;
  return it->second;
}

NodeId TopoMap::resolve(const std::string& id_or_name) const {
  if (allDigits(id_or_name)) {
    NodeId id = 0;
    try {
      id = std::stoll(id_or_name);
    } catch (const std::exception&) {
      throw InputError("node id " + id_or_name + " is out of range");
    }
    node(id);
    return id;
  }
  if (auto id = findByName(id_or_name)) return *id;
  throw InputError("no node named '" + id_or_name + "' in the map (give a node id or a name; " +
                   std::to_string(names_.size()) + " nodes are named)");
}

void TopoMap::checkName(const std::string& name, NodeId owner) const {
  if (allDigits(name))
    throw InputError("node name '" + name + "': names may not be all digits (those are ids)");
  if (hasSpace(name))
    throw InputError("node name '" + name + "': names may not contain whitespace");
  const auto it = names_.find(name);
  if (it != names_.end() && it->second != owner)
    throw InputError("node name '" + name + "' is already used by node " +
                     std::to_string(it->second));
}

void TopoMap::setName(NodeId id, const std::string& name) {
  MapNode& n = mutableNode(id);
  if (!name.empty()) checkName(name, id);
  if (!n.name.empty()) names_.erase(n.name);
  n.name = name;
  if (!name.empty()) names_[name] = id;
}

void TopoMap::addTag(NodeId id, const std::string& tag) {
  if (tag.empty() || hasSpace(tag) || tag.find(',') != std::string::npos)
    throw InputError("tag '" + tag + "': expected a non-empty word without spaces or commas");
  MapNode& n = mutableNode(id);
  if (!n.hasTag(tag)) n.tags.push_back(tag);
}

void TopoMap::removeTag(NodeId id, const std::string& tag) {
  MapNode& n = mutableNode(id);
  const auto it = std::find(n.tags.begin(), n.tags.end(), tag);
  if (it == n.tags.end())
    throw InputError("node " + std::to_string(id) + " has no tag '" + tag + "'");
  n.tags.erase(it);
}

void TopoMap::setOdometry(NodeId id, const std::optional<Pose2>& odometry) {
  mutableNode(id).odometry = odometry;
}

bool TopoMap::addEdge(const MapEdge& edge) {
  node(edge.from);
  node(edge.to);
  if (edge.from == edge.to)
    throw InputError("edge " + std::to_string(edge.from) + " -> " + std::to_string(edge.to) +
                     ": an edge must join two different nodes");
  if (!(edge.distance >= 0.0))
    throw InputError("edge " + std::to_string(edge.from) + " -> " + std::to_string(edge.to) +
                     ": distance must be a number >= 0");
  checkEdgePose(edge);
  if (hasEdge(edge.from, edge.to)) return false;
  edges_.emplace(EdgeKey{edge.from, edge.to}, edge);
  in_.insert({edge.to, edge.from});
  return true;
}

void TopoMap::setEdge(const MapEdge& edge) {
  if (hasEdge(edge.from, edge.to)) {
    if (!(edge.distance >= 0.0)) throw InputError("edge distance must be a number >= 0");
    checkEdgePose(edge);
    edges_[{edge.from, edge.to}] = edge;
    return;
  }
  addEdge(edge);
}

const MapEdge* TopoMap::findEdge(NodeId from, NodeId to) const {
  const auto it = edges_.find({from, to});
  return it == edges_.end() ? nullptr : &it->second;
}

const MapEdge& TopoMap::edge(NodeId from, NodeId to) const {
  if (const MapEdge* e = findEdge(from, to)) return *e;
  throw InputError("no edge " + std::to_string(from) + " -> " + std::to_string(to) + " in the map");
}

void TopoMap::removeEdge(NodeId from, NodeId to) {
  edge(from, to);
  edges_.erase({from, to});
  in_.erase({to, from});
}

std::vector<const MapEdge*> TopoMap::outEdges(NodeId id) const {
  std::vector<const MapEdge*> out;
  for (auto it = edges_.lower_bound({id, std::numeric_limits<NodeId>::min()});
       it != edges_.end() && it->first.first == id; ++it)
    out.push_back(&it->second);
  return out;
}

std::vector<const MapEdge*> TopoMap::inEdges(NodeId id) const {
  std::vector<const MapEdge*> out;
  for (auto it = in_.lower_bound({id, std::numeric_limits<NodeId>::min()});
       it != in_.end() && it->first == id; ++it)
    out.push_back(&edges_.at({it->second, id}));
  return out;
}

std::vector<int> TopoMap::traversals() const {
  std::vector<int> out;
  for (const auto& [t, order] : traversal_order_) out.push_back(t);
  return out;
}

std::vector<NodeId> TopoMap::traversalNodes(int traversal) const {
  std::vector<NodeId> out;
  const auto it = traversal_order_.find(traversal);
  if (it == traversal_order_.end()) return out;
  out.reserve(it->second.size());
  for (const auto& [time, id] : it->second) out.push_back(id);
  return out;
}

std::optional<NodeId> TopoMap::previousInTraversal(NodeId id) const {
  const MapNode& n = node(id);
  const auto& order = traversal_order_.at(n.traversal);
  auto it = order.find({n.time, id});
  if (it == order.begin()) return std::nullopt;
  return std::prev(it)->second;
}

int TopoMap::nextTraversal() const {
  return traversal_order_.empty() ? 0 : traversal_order_.rbegin()->first + 1;
}

std::vector<std::vector<NodeId>> TopoMap::components() const {
  // Union-find over dense indices.
  std::vector<NodeId> ids;
  ids.reserve(nodes_.size());
  for (const auto& [id, n] : nodes_) ids.push_back(id);
  auto index = [&](NodeId id) {
    return static_cast<std::size_t>(std::lower_bound(ids.begin(), ids.end(), id) - ids.begin());
  };
  std::vector<std::size_t> parent(ids.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& [key, e] : edges_) {
    const auto a = find(index(key.first)), b = find(index(key.second));
    if (a != b) parent[a] = b;
  }
  std::map<std::size_t, std::vector<NodeId>> groups;
  for (std::size_t i = 0; i < ids.size(); ++i) groups[find(i)].push_back(ids[i]);
  std::vector<std::vector<NodeId>> out;
  for (auto& [root, members] : groups) out.push_back(std::move(members));
  std::stable_sort(out.begin(), out.end(),
                   [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return out;
}

}  // namespace gnm
