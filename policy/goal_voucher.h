#pragma once

#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "mapping/distance_model.h"
#include "mapping/localizer.h"
#include "mapping/node_images.h"
#include "mapping/topo_map.h"
#include "policy/view_check.h"

namespace gnm {

struct GoalVouchOptions {
  // Feature geometry off: the model's nearest node is the goal, refused only when it is
  // predicted farther than absent_above (the authors' recipe has no goal check at all).
  bool check_views = true;
  // A photo the model places farther than this many steps from every node it scored shows no
  // place of the map (the model is trained to put other trajectories' frames at 20).
  double absent_above = 10.0;
  // A textured photo that no node's image shares a view with is taken on the model's word
  // only when the model places it this near (steps): the model's distances of photos of
  // unmapped places overlap those of mapped ones above this.
  double unverified_below = 3.0;
  // Nodes this many graph hops apart (either direction) or fewer are one place.
  int same_place_hops = 3;
  // A second place whose best node agrees with the photo in at least this share of the best
  // place's consistent matches makes the photo ambiguous.
  double rival_share = 0.75;
};

// A node that a goal photo may show.
struct GoalCandidate {
  NodeId node = -1;
  double distance = 0.0;  // the model's steps from the node's context to the photo
  ViewComparison view;    // the photo against the node's image
};

struct GoalVouch {
  enum class Verdict {
    kVouched,    // one place of the map shares the photo's view
    kModelOnly,  // no view to judge by (too little texture), or the model is sure on its own
    kAmbiguous,  // two places of the map share it
    kAbsent,     // nothing in the map shows it
  };
  Verdict verdict = Verdict::kAbsent;
  NodeId node = -1;       // the goal node (-1 when refused)
  double distance = 0.0;  // the model's steps from that node to the photo
  // Every node of the goal's place whose image shares the photo's view (node first; only
  // node when the model alone placed it): any of them will do as the end of a path.
  std::vector<NodeId> place;
  // For each of `place`, the turn (rad, + left) from the node's heading to the photo's; NaN
  // where no view was compared.
  std::vector<double> place_turns;
  // The model's best node and the verified ones, best first (the rival place's best included).
  std::vector<GoalCandidate> candidates;
  bool accepted() const { return verdict == Verdict::kVouched || verdict == Verdict::kModelOnly; }
  // One line: what was decided and on what evidence ("the goal image matches no place ...").
  std::string explain(const TopoMap& map) const;
  static const char* verdictName(Verdict v);
};

// Where in the map a goal photo was taken, and whether that can be vouched for: the model's
// distance from every candidate node's context to the photo (Localizer::localizeImage), and
// ViewCheck between the photo and every node's image. The photo names a place when the nodes
// whose images share its view (one turn, the same apparent size) form one place of the graph;
// it is ambiguous when two places do, and absent when none does and the model is not sure.
class GoalVoucher {
 public:
  GoalVoucher(const TopoMap& map, NodeImages& images, DistanceModel& model, Localizer& localizer,
              const ViewCheck& views, GoalVouchOptions options = {});

  GoalVouch vouch(const cv::Mat& goal);

 private:
  bool samePlace(NodeId a, NodeId b) const;
  double modelDistance(NodeId node, const cv::Mat& goal);
  // A node image's features, detected once (a map's images do not change while it is used).
  const ImageFeatures& nodeFeatures(const MapNode& node);

  const TopoMap& map_;
  NodeImages& images_;
  DistanceModel& model_;
  Localizer& localizer_;
  const ViewCheck& views_;
  GoalVouchOptions options_;
  std::map<NodeId, ImageFeatures> features_;
};

}  // namespace gnm
