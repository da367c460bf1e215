#include "mapping/localizer.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <set>
#include <stdexcept>

#include "mapping/node_context.h"

namespace gnm {
namespace {
constexpr double kSameImageMeanAbs =
    0.25;  // grey levels a pixel: the same pixels, not a look-alike
}  // namespace

Localizer::Localizer(const TopoMap& map, NodeImages& images, DistanceModel& model,
                     NodeEmbeddings& embeddings, LocalizerOptions options)
    : map_(map), images_(images), model_(model), embeddings_(embeddings), options_(options) {
  if (options_.window_ahead < 0 || options_.window_behind < 0)
    throw std::invalid_argument("Localizer: window sizes must be >= 0");
  if (options_.switch_after < 1)
    throw std::invalid_argument("Localizer: switch_after must be >= 1");
}

void Localizer::setPath(std::vector<NodeId> path) {
  for (NodeId id : path) map_.node(id);  // unknown ids are an error now, not mid-run
  path_ = std::move(path);
}

void Localizer::reset() {
  estimate_.reset();
  challenger_.reset();
  challenger_wins_ = 0;
}

void Localizer::setEstimate(NodeId id) {
  map_.node(id);
  estimate_ = id;
  challenger_.reset();
  challenger_wins_ = 0;
}

std::vector<NodeId> Localizer::window() const {
  std::vector<NodeId> out;
  if (!estimate_) return out;
  const NodeId e = *estimate_;
  const auto on_path = std::find(path_.begin(), path_.end(), e);
  if (on_path != path_.end()) {
    const long i = on_path - path_.begin();
    const long lo = std::max(0L, i - options_.window_behind);
    const long hi = std::min<long>(static_cast<long>(path_.size()) - 1, i + options_.window_ahead);
    out.push_back(e);
    for (long k = 1; i + k <= hi || i - k >= lo; ++k) {
      if (i + k <= hi) out.push_back(path_[i + k]);
      if (i - k >= lo) out.push_back(path_[i - k]);
    }
    return out;
  }
  // Off the path (or no path): the graph neighbourhood, nearest hops first; with a path, its
  // first nodes too, so the estimate can join it.
  std::set<NodeId> seen{e};
  out.push_back(e);
  auto bfs = [&](bool forward, int hops) {
    std::deque<std::pair<NodeId, int>> queue{{e, 0}};
    while (!queue.empty() && out.size() < options_.max_window) {
      const auto [id, depth] = queue.front();
      queue.pop_front();
      if (depth >= hops) continue;
      for (const MapEdge* edge : forward ? map_.outEdges(id) : map_.inEdges(id)) {
        const NodeId next = forward ? edge->to : edge->from;
        if (!seen.insert(next).second) continue;
        if (out.size() >= options_.max_window) break;
        out.push_back(next);
        queue.push_back({next, depth + 1});
      }
    }
  };
  bfs(true, options_.window_ahead);
  bfs(false, options_.window_behind);
  for (std::size_t k = 0; k < path_.size() && k <= static_cast<std::size_t>(options_.window_ahead);
       ++k)
    if (seen.insert(path_[k]).second) out.push_back(path_[k]);
  return out;
}

std::vector<std::pair<NodeId, float>> Localizer::score(const std::vector<cv::Mat>& context,
                                                       const std::vector<NodeId>& nodes) {
  std::vector<std::pair<NodeId, float>> out;
  if (nodes.empty()) return out;
  std::vector<cv::Mat> goals;
  goals.reserve(nodes.size());
  for (NodeId id : nodes) goals.push_back(images_.get(map_.node(id)));
  const std::vector<float> d = model_.distances(context, goals);
  if (d.size() != nodes.size())
    throw std::runtime_error("model " + model_.name() + " returned " + std::to_string(d.size()) +
                             " distances for " + std::to_string(nodes.size()) + " goals");
  for (std::size_t i = 0; i < nodes.size(); ++i) out.emplace_back(nodes[i], d[i]);
  return out;
}

std::vector<NodeId> Localizer::globalCandidates(const std::vector<float>& query, std::size_t k) {
  std::vector<NodeId> out;
  if (query.empty()) {
    // A model without embeddings: everything is a candidate.
    for (const auto& [id, n] : map_.nodes()) out.push_back(id);
    return out;
  }
  if (!embeddings_ready_) {
    embeddings_.computeAll();
    embeddings_ready_ = true;
  }
  for (const auto& [id, sim] : embeddings_.nearest(query, k)) out.push_back(id);
  return out;
}

Localization Localizer::update(const std::vector<cv::Mat>& context) {
  if (static_cast<int>(context.size()) != model_.contextLength())
    throw std::invalid_argument("Localizer::update: context has " + std::to_string(context.size()) +
                                " frames, the model needs " +
                                std::to_string(model_.contextLength()));
  Localization result;
  if (map_.nodeCount() == 0) {
    result.lost = true;
    return result;
  }
  if (estimate_ && !map_.hasNode(*estimate_)) reset();
  auto argmin = [](const std::vector<std::pair<NodeId, float>>& s) {
    return std::min_element(s.begin(), s.end(),
                            [](const auto& a, const auto& b) { return a.second < b.second; });
  };

  std::vector<std::pair<NodeId, float>> scores = score(context, window());
  const bool poor = scores.empty() || argmin(scores)->second > options_.relocalise_above;
  if (poor) {
    result.relocalised = true;
    const auto query = model_.embedding(context);
    std::vector<NodeId> candidates = globalCandidates(query, options_.relocalise_candidates);
    std::set<NodeId> have;
    for (const auto& [id, d] : scores) have.insert(id);
    candidates.erase(std::remove_if(candidates.begin(), candidates.end(),
                                    [&](NodeId id) { return have.count(id) != 0; }),
                     candidates.end());
    for (const auto& s : score(context, candidates)) scores.push_back(s);
  }
  const auto best = argmin(scores);
  result.best = best->first;
  result.best_distance = best->second;
  result.scores = scores;
  auto scoreOf = [&](NodeId id) {
    for (const auto& [n, d] : scores)
      if (n == id) return static_cast<double>(d);
    return std::numeric_limits<double>::infinity();
  };

  if (poor) {
    result.lost = best->second > options_.relocalise_above && !clearWinner(scores, best->second);
    // A good global winner replaces a window that was plainly wrong once it has won
    // switch_after updates in a row (places that look alike win one update, not several); when
    // lost, the estimate stays (or becomes the best guess, when there was none).
    if (!estimate_ || best->first == *estimate_) {
      result.switched = !estimate_;
      estimate_ = best->first;
      challenger_.reset();
      challenger_wins_ = 0;
    } else if (!result.lost) {
      if (challenger_ == best->first) {
        ++challenger_wins_;
      } else {
        challenger_ = best->first;
        challenger_wins_ = 1;
      }
      if (challenger_wins_ >= options_.switch_after) {
        estimate_ = best->first;
        result.switched = true;
        challenger_.reset();
        challenger_wins_ = 0;
      }
    }
  } else if (best->first == *estimate_) {
    challenger_.reset();
    challenger_wins_ = 0;
  } else {
    if (challenger_ == best->first) {
      ++challenger_wins_;
    } else {
      challenger_ = best->first;
      challenger_wins_ = 1;
    }
    if (best->second + options_.switch_margin <= scoreOf(*estimate_) ||
        challenger_wins_ >= options_.switch_after) {
      estimate_ = best->first;
      result.switched = true;
      challenger_.reset();
      challenger_wins_ = 0;
    }
  }
  result.node = estimate_;
  result.distance = estimate_ ? scoreOf(*estimate_) : 0.0;
  return result;
}

bool Localizer::clearWinner(const std::vector<std::pair<NodeId, float>>& scores,
                            double best) const {
  if (!std::isfinite(options_.lost_margin) || scores.size() < 4) return false;
  std::vector<float> d;
  d.reserve(scores.size());
  for (const auto& [id, v] : scores) d.push_back(v);
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2] - best >= options_.lost_margin;
}

std::vector<NodeId> Localizer::lookalikeCandidates(const cv::Mat& image, std::size_t k) {
  if (k == 0) return {};
  // Zero-mean, unit-norm grey thumbnails: their dot product is the normalised correlation.
  auto thumbnail = [](const cv::Mat& bgr) {
    cv::Mat grey, small;
    if (bgr.channels() == 3)
      cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
    else
      grey = bgr;
    cv::resize(grey, small, cv::Size(32, 24), 0, 0, cv::INTER_AREA);
    small.convertTo(small, CV_32F);
    small -= cv::mean(small)[0];
    const double norm = cv::norm(small);
    if (norm > 1e-6) small /= norm;
    return small;
  };
  const cv::Mat query = thumbnail(image);
  std::vector<std::pair<double, NodeId>> ranked;
  for (const auto& [id, node] : map_.nodes())
    ranked.emplace_back(-query.dot(thumbnail(images_.get(node))), id);
  const std::size_t n = std::min(k, ranked.size());
  std::partial_sort(ranked.begin(), ranked.begin() + static_cast<long>(n), ranked.end());
  std::vector<NodeId> out;
  for (std::size_t i = 0; i < n; ++i) out.push_back(ranked[i].second);
  return out;
}

GoalMatch Localizer::localizeImage(const cv::Mat& goal) {
  if (goal.empty()) throw std::invalid_argument("Localizer::localizeImage: empty goal image");
  if (map_.nodeCount() == 0) throw std::invalid_argument("Localizer::localizeImage: empty map");
  const std::vector<cv::Mat> goal_context(model_.contextLength(), goal);
  std::vector<NodeId> candidates =
      globalCandidates(model_.embedding(goal_context), options_.goal_candidates);
  // The embedding compares a static context of the goal with the nodes' moving contexts, which
  // can miss the very node the goal was taken at: add the nodes whose own images look most alike.
  for (NodeId id : lookalikeCandidates(goal, options_.goal_lookalikes))
    if (std::find(candidates.begin(), candidates.end(), id) == candidates.end())
      candidates.push_back(id);
  GoalMatch match;
  match.distance = std::numeric_limits<double>::infinity();
  const int length = model_.contextLength();
  for (NodeId id : candidates) {
    const std::vector<float> d = model_.distances(nodeContext(map_, images_, id, length), {goal});
    if (d.size() != 1) throw std::runtime_error("model " + model_.name() + " returned no distance");
    match.scores.emplace_back(id, d[0]);
    if (d[0] < match.distance) {
      match.distance = d[0];
      match.node = id;
    }
  }
  // A goal that is a node's own image (a frame picked from the map, its pixels unchanged) is that
  // node: the model's distance from a node to its own image is not reliably its smallest.
  for (NodeId id : candidates) {
    const cv::Mat image = images_.get(map_.node(id));
    if (image.size() != goal.size() || image.type() != goal.type()) continue;
    const double mean_abs =
        cv::norm(image, goal, cv::NORM_L1) / static_cast<double>(image.total() * image.channels());
    if (mean_abs < kSameImageMeanAbs) {
      match.node = id;
      match.distance = 0.0;
      break;
    }
  }
  return match;
}

}  // namespace gnm
