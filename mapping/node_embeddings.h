#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <utility>
#include <vector>

#include "mapping/distance_model.h"
#include "mapping/node_images.h"
#include "mapping/topo_map.h"

namespace gnm {

// The model's observation embeddings of a map's nodes (each from the node's context, see
// nodeContext()), computed on first use and kept; MapStore can persist them per model. Used to
// choose candidates cheaply by cosine similarity before the model scores them.
class NodeEmbeddings {
 public:
  using Progress = std::function<void(std::size_t done, std::size_t total)>;

  NodeEmbeddings(DistanceModel& model, const TopoMap& map, NodeImages& images);

  // Embeddings known already (loaded from the map); entries for unknown nodes are ignored.
  void preload(const std::map<NodeId, std::vector<float>>& known);
  const std::vector<float>& get(NodeId id);
  // Computes every missing node; returns how many were computed.
  std::size_t computeAll(const Progress& progress = {});
  const std::map<NodeId, std::vector<float>>& all() const { return embeddings_; }

  // The k nodes most similar to `query` (cosine, highest first) among those computed, skipping
  // any for which `skip` says true. Call computeAll() first to search the whole map.
  std::vector<std::pair<NodeId, float>> nearest(const std::vector<float>& query, std::size_t k,
                                                const std::function<bool(NodeId)>& skip = {}) const;

  // For every computed node, its k most similar other nodes (cosine, highest first), passing
  // over pairs for which `skip(a, b)` says true.
  std::map<NodeId, std::vector<NodeId>> allNearest(
      std::size_t k, const std::function<bool(NodeId, NodeId)>& skip = {}) const;

  static float cosine(const std::vector<float>& a, const std::vector<float>& b);

 private:
  DistanceModel& model_;
  const TopoMap& map_;
  NodeImages& images_;
  std::map<NodeId, std::vector<float>> embeddings_;
};

}  // namespace gnm
