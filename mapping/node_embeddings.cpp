#include "mapping/node_embeddings.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <stdexcept>

#include "mapping/node_context.h"

namespace gnm {
namespace {

// Rows of node embeddings compared at once in allNearest(): bounds the similarity block to
// kBlockRows x N floats.
constexpr int kBlockRows = 256;

void normalise(std::vector<float>& v) {
  double s = 0;
  for (float x : v) s += double(x) * x;
  const double n = std::sqrt(s);
  if (n > 0)
    for (float& x : v) x = static_cast<float>(x / n);
}

}  // namespace

NodeEmbeddings::NodeEmbeddings(DistanceModel& model, const TopoMap& map, NodeImages& images)
    : model_(model), map_(map), images_(images) {}

void NodeEmbeddings::preload(const std::map<NodeId, std::vector<float>>& known) {
  for (const auto& [id, v] : known)
    if (map_.hasNode(id) && !v.empty()) embeddings_[id] = v;
}

const std::vector<float>& NodeEmbeddings::get(NodeId id) {
  auto it = embeddings_.find(id);
  if (it != embeddings_.end()) return it->second;
  std::vector<float> e = model_.embedding(nodeContext(map_, images_, id, model_.contextLength()));
  return embeddings_.emplace(id, std::move(e)).first->second;
}

std::size_t NodeEmbeddings::computeAll(const Progress& progress) {
  std::size_t missing = 0;
  for (const auto& [id, n] : map_.nodes()) missing += embeddings_.count(id) ? 0 : 1;
  std::size_t done = 0;
  for (const auto& [id, n] : map_.nodes()) {
    if (embeddings_.count(id)) continue;
    get(id);
    ++done;
    if (progress) progress(done, missing);
  }
  return done;
}

float NodeEmbeddings::cosine(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size() || a.empty()) return -1.0f;
  double ab = 0, aa = 0, bb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ab += double(a[i]) * b[i];
    aa += double(a[i]) * a[i];
    bb += double(b[i]) * b[i];
  }
  if (aa <= 0 || bb <= 0) return 0.0f;
  return static_cast<float>(ab / std::sqrt(aa * bb));
}

std::vector<std::pair<NodeId, float>> NodeEmbeddings::nearest(
    const std::vector<float>& query, std::size_t k, const std::function<bool(NodeId)>& skip) const {
  std::vector<std::pair<NodeId, float>> scored;
  scored.reserve(embeddings_.size());
  for (const auto& [id, e] : embeddings_) {
    if (skip && skip(id)) continue;
    scored.emplace_back(id, cosine(query, e));
  }
  const std::size_t keep = std::min(k, scored.size());
  std::partial_sort(scored.begin(), scored.begin() + keep, scored.end(),
                    [](const auto& a, const auto& b) { return a.second > b.second; });
  scored.resize(keep);
  return scored;
}

std::map<NodeId, std::vector<NodeId>> NodeEmbeddings::allNearest(
    std::size_t k, const std::function<bool(NodeId, NodeId)>& skip) const {
  std::map<NodeId, std::vector<NodeId>> out;
  if (embeddings_.empty() || k == 0) return out;
  const int n = static_cast<int>(embeddings_.size());
  const int dim = static_cast<int>(embeddings_.begin()->second.size());
  if (dim == 0) return out;  // a model without embeddings proposes nothing here
  std::vector<NodeId> ids;
  cv::Mat m(n, dim, CV_32F);
  int row = 0;
  for (const auto& [id, e] : embeddings_) {
    if (static_cast<int>(e.size()) != dim)
      throw std::runtime_error("node embeddings differ in length (" + std::to_string(e.size()) +
                               " vs " + std::to_string(dim) + ")");
    std::vector<float> u = e;
    normalise(u);
    std::copy(u.begin(), u.end(), m.ptr<float>(row++));
    ids.push_back(id);
  }
  const std::size_t keep = std::min<std::size_t>(k, n - 1);
  std::vector<std::pair<float, int>> order;
  order.reserve(n);
  for (int start = 0; start < n; start += kBlockRows) {
    const int rows = std::min(kBlockRows, n - start);
    cv::Mat sim;
    cv::gemm(m.rowRange(start, start + rows), m, 1.0, cv::noArray(), 0.0, sim, cv::GEMM_2_T);
    for (int r = 0; r < rows; ++r) {
      const float* s = sim.ptr<float>(r);
      const int self = start + r;
      order.clear();
      for (int i = 0; i < n; ++i)
        if (i != self && !(skip && skip(ids[self], ids[i]))) order.emplace_back(-s[i], i);
      const std::size_t take = std::min(keep, order.size());
      std::partial_sort(order.begin(), order.begin() + take, order.end());
      std::vector<NodeId>& list = out[ids[self]];
      for (std::size_t i = 0; i < take; ++i) list.push_back(ids[order[i].second]);
    }
  }
  return out;
}

}  // namespace gnm
