#include "policy/place_verifier.h"

#include <algorithm>
#include <functional>

namespace gnm {
namespace {
constexpr double kOverMedian = 1.5;
}  // namespace

PlaceVerifier::PlaceVerifier(const VisualBearing& bearing, int min_matches)
    : bearing_(bearing), min_matches_(min_matches) {}

std::optional<NodeId> PlaceVerifier::verify(
    const cv::Mat& frame, const std::vector<std::pair<NodeId, cv::Mat>>& candidates) const {
  if (min_matches_ <= 0 || candidates.size() < 3) return std::nullopt;
  std::vector<std::pair<int, NodeId>> counts;  // matches, node
  counts.reserve(candidates.size());
  for (const auto& [id, image] : candidates) {
    const auto b = bearing_.estimate(frame, image);
    counts.emplace_back(b ? b->matches : 0, id);
  }
  std::sort(counts.begin(), counts.end(), std::greater<>());
  const int best = counts.front().first;
  const int median = counts[counts.size() / 2].first;
  if (best < min_matches_ || best < kOverMedian * median) return std::nullopt;
  return counts.front().second;
}

}  // namespace gnm
