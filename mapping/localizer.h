#pragma once

#include <cstddef>
#include <limits>
#include <opencv2/core.hpp>
#include <optional>
#include <utility>
#include <vector>

#include "mapping/distance_model.h"
#include "mapping/node_embeddings.h"
#include "mapping/node_images.h"
#include "mapping/topo_map.h"

namespace gnm {

struct LocalizerOptions {
  // The window scored each update: nodes up to this many steps behind and ahead of the estimate
  // along the planned path (or, without a path, this many hops along in- and out-edges).
  int window_behind = 1;
  int window_ahead = 4;         // the authors' localisation radius
  std::size_t max_window = 32;  // without a path, linked maps can fan out: nearest hops first
  // When every window score is above this (model steps), the window is taken to be the wrong
  // place and the whole map is searched: embedding prefilter, then model scores. Half the
  // distance the model was trained to give unrelated images (20).
  double relocalise_above = 10.0;
  std::size_t relocalise_candidates = 16;
  // Even above relocalise_above, a winner at least this many steps under the median of all the
  // nodes scored is a place, not noise: a static context (the robot waiting at the start), a
  // moved camera or new lighting inflate every distance but keep the right node in front.
  // Infinite: the absolute rule alone.
  double lost_margin = std::numeric_limits<double>::infinity();
  // Hysteresis: a rival replaces the estimate at once when it scores at least switch_margin
  // steps below it, or after winning switch_after updates in a row.
  double switch_margin = 1.0;
  int switch_after = 3;
  // Candidates for localising a goal image: its k most similar nodes (embedding cosine).
  std::size_t goal_candidates = 16;
  // Plus the nodes whose own images correlate best with the goal image (grey thumbnails).
  std::size_t goal_lookalikes = 8;
};

struct Localization {
  std::optional<NodeId> node;  // the estimate after this update (nullopt: none yet and lost)
  double distance = 0.0;       // predicted steps from the current context to the estimate
  NodeId best = -1;            // this update's raw winner, before hysteresis
  double best_distance = 0.0;
  bool switched = false;     // the estimate changed
  bool relocalised = false;  // the whole map was searched this update
  bool lost =
      false;  // even the global search found nothing under relocalise_above, nor a clear winner
  std::vector<std::pair<NodeId, float>> scores;  // the nodes scored, with their distances
};

struct GoalMatch {
  NodeId node = -1;       // the node from which the goal is predicted nearest
  double distance = 0.0;  // predicted steps from that node to the goal image
  std::vector<std::pair<NodeId, float>> scores;
};

// Where the robot is in the map, from its current observation context.
//
// Each update scores a window of nodes around the last estimate (along the planned path when
// one is set) with one batched DistanceModel::distances() call. When the best window score is
// above relocalise_above, or there is no estimate yet, it relocalises globally: the context's
// embedding picks the relocalise_candidates most similar nodes, the model scores them, and a
// good global winner replaces the estimate after switch_after wins in a row. Otherwise the estimate
// only moves to a rival that beats it by switch_margin or wins switch_after updates in a row, so it
// does not flicker between near-equal nodes while the robot stands still.
class Localizer {
 public:
  Localizer(const TopoMap& map, NodeImages& images, DistanceModel& model,
            NodeEmbeddings& embeddings, LocalizerOptions options = {});

  // The window follows this path (node ids in driving order); an empty path clears it.
  void setPath(std::vector<NodeId> path);
  // Forget the estimate (the next update localises globally) or set it (e.g. a known start).
  void reset();
  void setEstimate(NodeId id);
  std::optional<NodeId> estimate() const { return estimate_; }

  // `context`: contextLength() BGR frames, oldest first, the current frame last.
  Localization update(const std::vector<cv::Mat>& context);

  // The node from which an arbitrary goal image is predicted nearest: its most similar nodes by
  // embedding and by their own images, each scored by the model from the node's context to the
  // goal.
  GoalMatch localizeImage(const cv::Mat& goal);

  // The window an update would score now, nearest first.
  std::vector<NodeId> window() const;

 private:
  std::vector<std::pair<NodeId, float>> score(const std::vector<cv::Mat>& context,
                                              const std::vector<NodeId>& nodes);
  bool clearWinner(const std::vector<std::pair<NodeId, float>>& scores, double best) const;
  std::vector<NodeId> lookalikeCandidates(const cv::Mat& image, std::size_t k);
  std::vector<NodeId> globalCandidates(const std::vector<float>& query, std::size_t k);

  const TopoMap& map_;
  NodeImages& images_;
  DistanceModel& model_;
  NodeEmbeddings& embeddings_;
  LocalizerOptions options_;
  std::vector<NodeId> path_;
  std::optional<NodeId> estimate_;
  std::optional<NodeId> challenger_;
  int challenger_wins_ = 0;
  bool embeddings_ready_ = false;
};

}  // namespace gnm
