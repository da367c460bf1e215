#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "mapping/distance_model.h"
#include "mapping/map_edge.h"
#include "mapping/node_embeddings.h"
#include "mapping/node_images.h"
#include "mapping/topo_map.h"

namespace gnm {

struct LinkerOptions {
  // An edge a -> b is added when the model predicts fewer than this many steps from a to b.
  static constexpr double kDefaultThreshold = 3.0;  // the authors' close_threshold
  double threshold = kDefaultThreshold;
  // Candidates by observation similarity: each node's k most similar nodes (any traversal).
  std::size_t top_k = 5;
  // Candidates by odometry, within a traversal only (odometry drifts between traversals):
  // nodes closer than this many metres.
  double odometry_radius = 1.0;
  // Nodes of one traversal captured less than this many seconds apart are left to the temporal
  // chain (which already joins them) and never proposed: within a traversal, candidates are
  // revisits (loops), not the next few nodes.
  double min_revisit_seconds = 10.0;
  // With a PlaceCheck, also each node's this many most similar nodes of other traversals: the
  // embedding's nearest five miss much of the same place seen at another speed.
  std::size_t place_top_k = 20;
  // The most goal images scored in one DistanceModel::distances() call.
  std::size_t batch = 32;
};

struct LinkReport {
  std::size_t candidate_pairs = 0;  // unordered pairs proposed
  std::size_t scored = 0;           // directed (from, to) distances computed
  std::size_t model_calls = 0;
  std::size_t embeddings_computed = 0;
  std::size_t place_checked = 0;  // pairs over the threshold asked of the PlaceCheck
  std::size_t by_place = 0;       // of the added, the ones the PlaceCheck vouched for
  std::vector<MapEdge> added;
};

// A second opinion, from something other than the model, on whether two nodes of different
// traversals show the same place (policy's feature geometry implements it). The model's
// distance between the same place seen on two traversals misses the threshold where nodes are
// far apart (a fast robot's, 1-2 m) or the light differs; a pair the check vouches for is
// linked anyway, with the model's distance as its cost. Only corresponding nodes are: a node's
// best match in the other traversal, where it is best the other way too.
class PlaceCheck {
 public:
  virtual ~PlaceCheck() = default;
  // How strongly the two images show one place (higher: more alike); nullopt when they do not.
  // `map` holds both nodes (a check may look at their neighbours).
  virtual std::optional<double> samePlace(const TopoMap& map, const MapNode& from,
                                          const cv::Mat& from_image, const MapNode& to,
                                          const cv::Mat& to_image) = 0;
};

// Adds directed "linked" edges between nodes of the same or different traversals where the
// model predicts a short temporal distance. Scaling: candidates are chosen cheaply first (top-k
// embedding cosine similarity over the whole map, plus the odometry neighbourhood within a
// traversal; both skip pairs the temporal chain already joins closely), then each direction of
// each candidate pair is scored by the model, batched as one
// distances() call per "from" node (its context, see nodeContext()) and up to `batch` goals.
// Pairs already joined in a direction are not rescored in that direction.
class Linker {
 public:
  using Progress =
      std::function<void(const std::string& stage, std::size_t done, std::size_t total)>;

  // `place`: optional, not owned; consulted for pairs of different traversals over the threshold.
  Linker(DistanceModel& model, NodeImages& images, LinkerOptions options = {},
         PlaceCheck* place = nullptr);
  LinkReport link(TopoMap& map, NodeEmbeddings& embeddings, const Progress& progress = {});

  // The unordered candidate pairs (a < b) link() would consider, for inspection and tests.
  std::vector<std::pair<NodeId, NodeId>> candidates(const TopoMap& map, NodeEmbeddings& embeddings);

 private:
  DistanceModel& model_;
  NodeImages& images_;
  LinkerOptions options_;
  PlaceCheck* place_;
};

}  // namespace gnm
