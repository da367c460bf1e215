#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <utility>
#include <vector>

#include "mapping/map_node.h"
#include "policy/visual_bearing.h"

namespace gnm {

// A second opinion on where the robot is, from geometry instead of the model: the candidate
// whose image shares the most ORB matches with the current frame (VisualBearing's ratio-tested,
// plausibility-gated matches), when it has at least `min_matches` and 1.5 times the median
// candidate's. Feature matches survive much of what throws a learned distance off (a camera
// moved or re-mounted, new light); the navigator asks only when the model's window looked wrong.
class PlaceVerifier {
 public:
  PlaceVerifier(const VisualBearing& bearing, int min_matches);

  // `candidates`: nodes with their images; nullopt when none stands out (or fewer than 3).
  std::optional<NodeId> verify(const cv::Mat& frame,
                               const std::vector<std::pair<NodeId, cv::Mat>>& candidates) const;

 private:
  const VisualBearing& bearing_;
  int min_matches_;
};

}  // namespace gnm
