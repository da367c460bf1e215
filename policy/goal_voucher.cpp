#include "policy/goal_voucher.h"

#include <algorithm>
#include <cstdio>
#include <deque>
#include <limits>
#include <set>
#include <stdexcept>

#include "mapping/node_context.h"

namespace gnm {
namespace {

// Two places that both share the photo's view: the model decides between them only when it
// puts one at least this many steps nearer than the other.
constexpr double kModelSeparates = 3.0;
// The verified nodes a vouch lists (the goal node first), for the user to see.
constexpr std::size_t kListed = 4;

std::string describeNode(const TopoMap& map, NodeId id) {
  const MapNode& n = map.node(id);
  std::string s = "node " + std::to_string(id) + " (traversal " + std::to_string(n.traversal);
  if (!n.name.empty()) s += ", '" + n.name + "'";
  return s + ")";
}

}  // namespace

const char* GoalVouch::verdictName(Verdict v) {
  switch (v) {
    case Verdict::kVouched:
      return "vouched";
    case Verdict::kModelOnly:
      return "model_only";
    case Verdict::kAmbiguous:
      return "ambiguous";
    case Verdict::kAbsent:
      return "absent";
  }
  return "?";
}

std::string GoalVouch::explain(const TopoMap& map) const {
  char s[512];
  const GoalCandidate* best = candidates.empty() ? nullptr : &candidates.front();
  switch (verdict) {
    case Verdict::kVouched:
      std::snprintf(s, sizeof s, "the goal image shows %s: %s; the model puts it %.1f steps away",
                    describeNode(map, node).c_str(), best->view.str().c_str(), distance);
      return s;
    case Verdict::kModelOnly:
      std::snprintf(s, sizeof s, "the goal image is nearest %s by the model alone, %.1f steps (%s)",
                    describeNode(map, node).c_str(), distance,
                    best && !best->view.textured ? "too little texture to check its view"
                                                 : "no node's image shares its view");
      return s;
    case Verdict::kAmbiguous:
      std::snprintf(s, sizeof s,
                    "the goal image matches two places of the map: %s (%d features agree) and %s "
                    "(%d); give a photo of one of them, or a node",
                    describeNode(map, candidates[0].node).c_str(), candidates[0].view.consistent,
                    describeNode(map, candidates[1].node).c_str(), candidates[1].view.consistent);
      return s;
    case Verdict::kAbsent:
      if (!best) return "the goal image matches no place in the map";
      std::snprintf(s, sizeof s,
                    "the goal image matches no place in the map (best: node %d, %.1f steps; %s); "
                    "record a traversal that passes there, or give another photo",
                    static_cast<int>(best->node), best->distance,
                    best->view.textured ? "no node's image shares its view"
                                        : "too little texture to check its view");
      return s;
  }
  return "?";
}

GoalVoucher::GoalVoucher(const TopoMap& map, NodeImages& images, DistanceModel& model,
                         Localizer& localizer, const ViewCheck& views, GoalVouchOptions options)
    : map_(map),
      images_(images),
      model_(model),
      localizer_(localizer),
      views_(views),
      options_(options) {}

double GoalVoucher::modelDistance(NodeId node, const cv::Mat& goal) {
  const std::vector<float> d =
      model_.distances(nodeContext(map_, images_, node, model_.contextLength()), {goal});
  if (d.size() != 1) throw std::runtime_error("model " + model_.name() + " returned no distance");
  return d[0];
}

const ImageFeatures& GoalVoucher::nodeFeatures(const MapNode& node) {
  if (const auto it = features_.find(node.id); it != features_.end()) return it->second;
  return features_.emplace(node.id, views_.matcher().detect(images_.get(node))).first->second;
}

bool GoalVoucher::samePlace(NodeId a, NodeId b) const {
  std::set<NodeId> seen{a};
  std::deque<std::pair<NodeId, int>> frontier{{a, 0}};
  while (!frontier.empty()) {
    const auto [id, hops] = frontier.front();
    frontier.pop_front();
    if (id == b) return true;
    if (hops >= options_.same_place_hops) continue;
    auto visit = [&](NodeId next) {
      if (seen.insert(next).second) frontier.emplace_back(next, hops + 1);
    };
    for (const MapEdge* e : map_.outEdges(id)) visit(e->to);
    for (const MapEdge* e : map_.inEdges(id)) visit(e->from);
  }
  return false;
}

GoalVouch GoalVoucher::vouch(const cv::Mat& goal) {
  if (goal.empty()) throw std::invalid_argument("GoalVoucher::vouch: empty goal image");
  const GoalMatch match = localizer_.localizeImage(goal);
  GoalVouch out;
  GoalCandidate model_best{match.node, match.distance, {}};
  const ImageFeatures goal_features = views_.matcher().detect(goal);
  if (options_.check_views && match.node >= 0)
    model_best.view = views_.compare(goal_features, nodeFeatures(map_.node(match.node)));
  out.candidates.push_back(model_best);
  auto byModel = [&](GoalVouch::Verdict unverified) {
    out.node = match.node;
    out.distance = match.distance;
    out.verdict = match.node < 0 || match.distance > options_.absent_above
                      ? GoalVouch::Verdict::kAbsent
                      : unverified;
    if (out.verdict == GoalVouch::Verdict::kAbsent) out.node = -1;
    if (out.node >= 0) {
      out.place = {out.node};
      out.place_turns = {std::numeric_limits<double>::quiet_NaN()};
    }
    return out;
  };
  if (!options_.check_views) return byModel(GoalVouch::Verdict::kModelOnly);

  std::vector<GoalCandidate> verified;
  for (const auto& [id, node] : map_.nodes()) {
    GoalCandidate c{id, 0.0, views_.compare(goal_features, nodeFeatures(node))};
    if (c.view.same_place) verified.push_back(c);
  }
  std::sort(verified.begin(), verified.end(), [](const GoalCandidate& a, const GoalCandidate& b) {
    return a.view.consistent > b.view.consistent;
  });
  if (verified.empty()) {
    // Nothing shares the view: a textured photo stands on the model's word only where it is sure.
    if (static_cast<int>(goal_features.azimuths.size()) >= views_.options().min_features &&
        !(match.distance <= options_.unverified_below)) {
      out.verdict = GoalVouch::Verdict::kAbsent;
      return out;
    }
    return byModel(GoalVouch::Verdict::kModelOnly);
  }
  GoalCandidate best = verified.front();
  best.distance = modelDistance(best.node, goal);
  const auto rival_it = std::find_if(verified.begin(), verified.end(), [&](const GoalCandidate& c) {
    return !samePlace(best.node, c.node);
  });
  out.candidates.clear();
  if (rival_it != verified.end() &&
      rival_it->view.consistent >= options_.rival_share * best.view.consistent) {
    GoalCandidate rival = *rival_it;
    rival.distance = modelDistance(rival.node, goal);
    if (rival.distance + kModelSeparates <= best.distance) {
      std::swap(best, rival);
    } else if (!(best.distance + kModelSeparates <= rival.distance)) {
      out.verdict = GoalVouch::Verdict::kAmbiguous;
      out.candidates = {best, rival};
      return out;
    }
  }
  out.verdict = GoalVouch::Verdict::kVouched;
  out.node = best.node;
  out.distance = best.distance;
  // The views compared the photo (current) with the node (target): the turn that faces the
  // node's heading from the photo's, so the photo's from the node's is its negative.
  out.place = {best.node};
  out.place_turns = {-best.view.yaw};
  for (const GoalCandidate& c : verified)
    if (c.node != best.node && samePlace(best.node, c.node)) {
      out.place.push_back(c.node);
      out.place_turns.push_back(-c.view.yaw);
    }
  out.candidates.push_back(best);
  for (GoalCandidate c : verified) {
    if (c.node == best.node) continue;
    if (out.candidates.size() >= kListed) break;
    c.distance = modelDistance(c.node, goal);
    out.candidates.push_back(c);
  }
  return out;
}

}  // namespace gnm
