#include "mapping/node_context.h"

#include <algorithm>
#include <stdexcept>

namespace gnm {

std::vector<NodeId> nodeContextIds(const TopoMap& map, NodeId id, int length) {
  if (length < 1) throw std::invalid_argument("nodeContextIds: length must be >= 1");
  std::vector<NodeId> ids{id};
  NodeId current = id;
  while (static_cast<int>(ids.size()) < length) {
    const auto prev = map.previousInTraversal(current);
    if (!prev) break;
    ids.push_back(*prev);
    current = *prev;
  }
  while (static_cast<int>(ids.size()) < length) ids.push_back(ids.back());
  std::reverse(ids.begin(), ids.end());
  return ids;
}

std::vector<cv::Mat> nodeContext(const TopoMap& map, NodeImages& images, NodeId id, int length) {
  std::vector<cv::Mat> out;
  out.reserve(length);
  for (NodeId n : nodeContextIds(map, id, length)) out.push_back(images.get(map.node(n)));
  return out;
}

}  // namespace gnm
