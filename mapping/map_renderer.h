#pragma once

#include <opencv2/core.hpp>

#include "mapping/node_images.h"
#include "mapping/topo_map.h"

namespace gnm {

struct MapRenderOptions {
  int width = 1600;         // pixels; the height follows the map's aspect ratio
  int thumbnail = 56;       // thumbnail width in pixels (0: none)
  int max_thumbnails = 60;  // every k-th node of a traversal gets one, up to about this many
};

// A picture of the graph: nodes where odometry put them (nodes without odometry, as imported
// from a bare topomap, in a row per traversal), directed edges coloured by predicted distance
// (a colour bar gives the scale; linked and manual edges are drawn thicker than temporal ones),
// nodes coloured by traversal, names written beside their nodes, and thumbnails of the captured
// images joined to their nodes. Traversals joined by links with a pose (map link) are drawn in
// one frame through those poses (traversalAlignment); the others in their own, as recorded.
cv::Mat renderMap(const TopoMap& map, NodeImages& images, const MapRenderOptions& options = {});

}  // namespace gnm
