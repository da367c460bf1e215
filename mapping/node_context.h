#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "mapping/node_images.h"
#include "mapping/topo_map.h"

namespace gnm {

// The observation context a DistanceModel needs for a map node ("from" this node).
//
// A map keeps one frame per node, not the frames the robot saw just before it, so a node's
// context is the node itself preceded by its temporal predecessors in its own traversal (capture
// order), oldest first, newest (the node) last; near the start of a traversal the context is
// padded by repeating the traversal's first node. With nodes recorded every dt seconds this
// context is spaced dt apart rather than the model's training spacing: an approximation, the
// same for every node, that lets every map node be scored as an observation.
std::vector<cv::Mat> nodeContext(const TopoMap& map, NodeImages& images, NodeId id, int length);

// The ids that nodeContext() uses, oldest first (repeats at the start when padded).
std::vector<NodeId> nodeContextIds(const TopoMap& map, NodeId id, int length);

}  // namespace gnm
