#pragma once

#include <string>

#include "mapping/map_node.h"
#include "mapping/topo_map.h"

namespace gnm {

// Why the map has no path from `from` to `to`, in words that say how to fix it. Edges point the
// way a traversal was driven, so a map of one traversal has no way back:
//
//   no path from node 38 back to node 0: the map has only traversal 0 (outbound, node 0 to
//   node 38), and its edges point the way it was driven; record the return with `gnm map record
//   --append`, driving from node 38's place to node 0's, then link it with `gnm map link`
//
// Nodes that no edge joins, even one way, are told to link the traversals instead. Call it when
// the Planner found no path; the one place that explains it (plan, map, mission check, the
// navigator's no_path). InputError for an unknown node.
std::string explainNoPath(const TopoMap& map, NodeId from, NodeId to);

}  // namespace gnm
