#pragma once

#include <optional>

#include "core/pose.h"
#include "mapping/map_node.h"
#include "mapping/map_store.h"
#include "mapping/topo_map.h"

namespace gnm {

// Where a traversal started in a simulated world, as the simulator harness placed the robot
// (world frame). `gnm map record --sim` stores it in the map's metadata under the key
// "traversal.T.world_start" ("x y yaw"), an extra row that older builds ignore; maps recorded
// before it, on hardware or imported have none. Only the simulator harness (cli/, eval/) reads
// it, to put a simulated robot where a user would start it; the navigator never does (it would
// be ground truth).
void saveWorldStart(MapStore& store, int traversal, const Pose2& pose);
// nullopt when the traversal has none; InputError naming the map and key for a damaged value.
std::optional<Pose2> loadWorldStart(MapStore& store, int traversal);

// The map's first node, where its first traversal (lowest id) starts: the teach start.
struct TeachStart {
  NodeId node = -1;
  int traversal = 0;
  // Its world pose: the traversal's world start composed with the node's odometry (which starts
  // at zero where the robot was placed); nullopt when the map does not store a world start.
  std::optional<Pose2> pose;
};
// InputError when the map has no nodes.
TeachStart teachStart(MapStore& store, const TopoMap& map);

}  // namespace gnm
