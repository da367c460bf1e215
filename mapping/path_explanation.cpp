#include "mapping/path_explanation.h"

#include <algorithm>

namespace gnm {
namespace {

std::string nodeText(NodeId id) { return "node " + std::to_string(id); }

// "traversal 0 (node 0 to node 38)"
std::string traversalText(const TopoMap& map, int traversal, const std::string& what = "") {
  const auto nodes = map.traversalNodes(traversal);
  std::string s = "traversal " + std::to_string(traversal) + " (" + what;
  if (!nodes.empty())
    s += (what.empty() ? "" : ", ") + nodeText(nodes.front()) + " to " + nodeText(nodes.back());
  return s + ")";
}

}  // namespace

std::string explainNoPath(const TopoMap& map, NodeId from, NodeId to) {
  const MapNode& a = map.node(from);
  const MapNode& b = map.node(to);
  const bool back =
      a.traversal == b.traversal && (b.time < a.time || (b.time == a.time && to < from));
  std::string s = "no path from " + nodeText(from) + (back ? " back to " : " to ") + nodeText(to);
  const std::vector<std::vector<NodeId>> parts = map.components();
  const std::vector<NodeId>* part = nullptr;  // the one `from` is in
  for (const auto& c : parts)
    if (std::binary_search(c.begin(), c.end(), from)) part = &c;
  if (!std::binary_search(part->begin(), part->end(), to))
    return s + ": no edge joins them, not even one way (" + nodeText(from) + " is on " +
           traversalText(map, a.traversal) + ", " + nodeText(to) + " on " +
           traversalText(map, b.traversal) +
           "); link the traversals with `gnm map link MAP --model M` where they pass the same "
           "places, or record one between them with `gnm map record --append`";
  // Traversals with no node joined to theirs: recorded, perhaps the other way, but not linked.
  std::string apart;
  for (int t : map.traversals()) {
    const auto nodes = map.traversalNodes(t);
    const bool joined = std::any_of(nodes.begin(), nodes.end(), [&](NodeId n) {
      return std::binary_search(part->begin(), part->end(), n);
    });
    if (!joined) apart += (apart.empty() ? "" : ", ") + traversalText(map, t);
  }
  if (!apart.empty())
    return s + ": edges point the way each traversal was driven, and " + apart +
           " is not joined to the part of the map they are on; link the map with `gnm map link "
           "MAP --model M` (it joins places the model finds close, seen facing the same way), or "
           "record a traversal from " +
           nodeText(from) + "'s place to " + nodeText(to) +
           "'s with `gnm map record --append` and link it";
  const std::vector<int> traversals = map.traversals();
  const std::string fix = "record " + std::string(back ? "the return" : "one that does") +
                          " with `gnm map record --append`, driving from " + nodeText(from) +
                          "'s place to " + nodeText(to) + "'s, then link it with `gnm map link`";
  if (traversals.size() == 1)
    return s + ": the map has only " + traversalText(map, traversals[0], back ? "outbound" : "") +
           ", and its edges point the way it was driven; " + fix;
  std::string list;
  for (int t : traversals) list += (list.empty() ? "" : ", ") + traversalText(map, t);
  return s + ": edges point the way each traversal was driven, and none of the map's traversals (" +
         list + ") leads from one to the other; " + fix;
}

}  // namespace gnm
